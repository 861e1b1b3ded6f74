"""What the command-line programs share: argument types for argparse and the mesh
loader of ``--mesh``. Used by ``python -m softpipe.demo``, ``python -m softpipe.report``,
``python -m softpipe.bench`` and the scripts in ``examples/``."""

from __future__ import annotations

import argparse
import io
import logging
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from .context import MAX_VIEWPORT

if TYPE_CHECKING:
    import trimesh

MAX_FRAMES = 360


def show_compiling() -> None:
    """Print softpipe's progress messages (the logger ``"softpipe"`` at INFO, such as
    "compiling the fragment loop of ...") on stderr, so a cold first run is not silent."""
    log = logging.getLogger("softpipe")
    if not log.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(message)s"))
        log.addHandler(handler)
    log.setLevel(logging.INFO)


def parse_size(text: str) -> tuple[int, int]:
    """``WIDTHxHEIGHT`` as (width, height), for argparse (``type=parse_size``)."""
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, got {text!r}") from None
    if not (0 < width <= MAX_VIEWPORT and 0 < height <= MAX_VIEWPORT):
        raise argparse.ArgumentTypeError(f"sizes must lie in 1..{MAX_VIEWPORT}, got {text!r}")
    return width, height


def parse_frames(text: str) -> int:
    """A frame count in 1..MAX_FRAMES, for argparse."""
    try:
        frames = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number of frames, got {text!r}") \
            from None
    if not 1 <= frames <= MAX_FRAMES:
        raise argparse.ArgumentTypeError(f"frames must lie in 1..{MAX_FRAMES}, got {frames}")
    return frames


TEXT_FORMATS = ("obj", "off")
"""Mesh formats that are text, which :func:`load_model` decodes itself."""


def load_model(path: Path) -> trimesh.Trimesh:
    """The mesh in ``path`` (any format trimesh loads); ValueError if there is none.

    OBJ and OFF files are decoded here, as UTF-8 or else as Latin-1 (in which every byte
    is a character; their numbers and keywords are ASCII either way): trimesh would turn
    to charset_normalizer for a file that is not UTF-8, and softpipe does not depend on
    it. Their material and texture files are still found beside ``path``.
    """
    import trimesh  # here, not at import: 0.1 s of every start
    path = Path(path)
    kind = path.suffix.lower().lstrip(".")
    try:
        if kind in TEXT_FORMATS:
            model = trimesh.load(io.StringIO(_text(path)), file_type=kind, force="mesh",
                                 resolver=trimesh.resolvers.FilePathResolver(str(path)))
        else:
            model = trimesh.load(path, force="mesh")
    except Exception as error:  # trimesh raises many kinds
        raise ValueError(f"cannot load --mesh {path}: {error}") from None
    if not isinstance(model, trimesh.Trimesh) or len(model.faces) == 0:
        raise ValueError(f"cannot load --mesh {path}: it holds no triangles")
    return model


def _text(path: Path) -> str:
    """The file's text: UTF-8, or Latin-1 where it is not UTF-8."""
    data = path.read_bytes()
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")
