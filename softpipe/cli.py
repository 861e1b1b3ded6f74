"""What the command-line programs share: argument types for argparse, the checks of
output paths and the writing of whole files, ``--version`` and plain-text help, the
compiling notice and the progress bar, and the mesh loader of ``--mesh``. Used by
``python -m softpipe.demo``, ``python -m softpipe.report``, ``python -m softpipe.bench``
and the scripts in ``examples/``."""

from __future__ import annotations

import argparse
import io
import logging
import os
import re
import sys
import tempfile
import time
from collections.abc import Collection, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

from . import __version__
from .compile_cache import compiled_loops
from .context import MAX_VIEWPORT

if TYPE_CHECKING:
    import trimesh

MAX_FRAMES = 360


def parser_for(prog: str, doc: str | None) -> argparse.ArgumentParser:
    """An argparse parser for ``prog`` (``python -m softpipe.demo``; ``softpipe-demo``
    when that console script runs it) described by the module docstring ``doc`` in
    plain text (:func:`plain_text`, its line breaks kept), with ``--version``."""
    script = "softpipe-" + prog.rsplit(".", 1)[-1]
    if Path(sys.argv[0]).name == script:
        prog = script
    parser = argparse.ArgumentParser(prog=prog, description=plain_text(doc or ""),
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"softpipe {__version__}")
    return parser


_ROLE = re.compile(r":[a-z]+(?::[a-z]+)?:`(~?)([^`<]*?)\s*(?:<[^`>]*>)?`")
"""A Sphinx role: its name between colons, then its target in backquotes, which may
start with a tilde (show the last part only) or be a title followed by <target>."""


def plain_text(rst: str) -> str:
    """``rst`` with Sphinx roles and inline literals as the words they show, for
    ``--help``: a role shows its target (its last dotted part after a tilde, its title
    where it has one), an inline literal loses its double backquotes."""
    def shown(match: re.Match) -> str:
        tilde, text = match.groups()
        return text.rsplit(".", 1)[-1] if tilde else text
    return _ROLE.sub(shown, rst).replace("``", "")


def check_output(parser: argparse.ArgumentParser, option: str, path: Path,
                 suffixes: Collection[str]) -> None:
    """Exit 2 (``parser.error``: one line, before any work) unless a file ending in one
    of ``suffixes`` can be written at ``path``: the name must have such an extension,
    not be a folder, and lie in a folder that exists and takes new files (tried with a
    temporary file, removed at once)."""
    if path.suffix.lower() not in suffixes:
        parser.error(f"{option} {path}: expected a file name ending in "
                     f"{', '.join(sorted(suffixes))}")
    if path.is_dir():
        parser.error(f"{option} {path}: is a folder; give a file name")
    check_folder(parser, option, path.parent)


def check_folder(parser: argparse.ArgumentParser, option: str, folder: Path) -> None:
    """Exit 2 unless ``folder`` exists and takes new files (see :func:`check_output`)."""
    if not folder.is_dir():
        parser.error(f"{option}: there is no folder {folder}")
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as error:
        parser.error(f"{option}: cannot write in {folder} ({error.strerror or error})")


@contextmanager
def replaced_at_end(path: Path) -> Iterator[Path]:
    """A temporary file next to ``path`` to write, renamed to ``path`` when the block
    ends and removed if it fails: an error or Ctrl-C leaves no partial file, and an older
    ``path`` as it was. The temporary name keeps the extension, which writers read."""
    path = Path(path)
    temporary = path.with_name(f"{path.stem}.{os.getpid()}.partial{path.suffix}")
    try:
        yield temporary
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    os.replace(temporary, path)


COMPILING = "compiling softpipe's kernels for this machine (first run only, ~30 s)..."
"""The line a command prints on stderr before softpipe compiles (:func:`announce_compiling`)."""


class _CompilingNotice(logging.Handler):
    """Prints :data:`COMPILING` on stderr (or ``stream``) once, at the first "compiling"
    message of softpipe's logger; the messages themselves are not printed."""

    def __init__(self, stream: TextIO | None = None) -> None:
        super().__init__(logging.INFO)
        self.stream, self.shown = stream, False

    def show(self) -> None:
        if not self.shown:
            self.shown = True
            stream = sys.stderr if self.stream is None else self.stream
            stream.write(COMPILING + "\n")
            stream.flush()

    def emit(self, record: logging.LogRecord) -> None:
        try:
            if "compiling" in record.getMessage():
                self.show()
        except Exception:               # a closed stream must not stop a draw
            self.handleError(record)


def announce_compiling(quiet: bool = False, stream: TextIO | None = None) -> None:
    """Say :data:`COMPILING` on stderr (or ``stream``), once a process, when softpipe is
    about to compile: at once where the compile cache holds no compiled fragment loop
    of this softpipe (a cold cache: the first run, or the first after an upgrade), else
    when a loop the cache has not seen starts compiling (softpipe's logger says so).
    Printed whether or not stderr is a terminal, since half a minute of silence looks
    like a hang in a log too; nothing with ``quiet``."""
    if quiet:
        return
    log = logging.getLogger("softpipe")
    notice = next((h for h in log.handlers if isinstance(h, _CompilingNotice)), None)
    if notice is None:
        notice = _CompilingNotice(stream)
        log.addHandler(notice)
    if log.getEffectiveLevel() > logging.INFO:
        log.setLevel(logging.INFO)
    if not compiled_loops():
        notice.show()


class Progress:
    """``[#####.........] 2.4/11 label, 12 s left`` on one stderr line, redrawn in place:
    the one progress bar of the command line (the report's techniques, the demo's
    frames). Only where the stream is a terminal, and not with ``quiet``: a log or a pipe
    gets nothing."""

    def __init__(self, total: float, stream: TextIO | None = None, width: int = 30,
                 quiet: bool = False):
        self.total, self.width = max(total, 1), width
        self.stream = sys.stderr if stream is None else stream
        self.shown = not quiet and getattr(self.stream, "isatty", lambda: False)()
        self.started = time.perf_counter()

    def show(self, done: float, label: str) -> None:
        """Redraw the bar at ``done`` of ``total``, with the time left at the rate so far."""
        if not self.shown:
            return
        filled = int(self.width * min(done / self.total, 1.0))
        line = f"[{'#' * filled}{'.' * (self.width - filled)}] {done:.1f}/{self.total} {label}"
        if 0 < done < self.total:
            left = (time.perf_counter() - self.started) * (self.total - done) / done
            line += f", {left:.0f} s left"
        self.stream.write("\r" + line[:120].ljust(120))
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()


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


def load_model(path: Path) -> trimesh.Trimesh | trimesh.Scene:
    """The mesh in ``path`` (any format trimesh loads; a GLB, glTF or multi-body file as
    the Scene trimesh returns, which ``as_mesh`` joins); ValueError if it holds no
    triangles.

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
            model = trimesh.load(io.StringIO(_text(path)), file_type=kind,
                                 resolver=trimesh.resolvers.FilePathResolver(str(path)))
        else:
            model = trimesh.load(path)   # not force="mesh": it copies (SciPy for face colours)
    except Exception as error:  # trimesh raises many kinds
        raise ValueError(f"cannot load --mesh {path}: {error}") from None
    parts = model.geometry.values() if isinstance(model, trimesh.Scene) else [model]
    if not isinstance(model, trimesh.Trimesh | trimesh.Scene) or not any(
            isinstance(part, trimesh.Trimesh) and len(part.faces) for part in parts):
        raise ValueError(f"cannot load --mesh {path}: it holds no triangles")
    return model


def _text(path: Path) -> str:
    """The file's text: UTF-8, or Latin-1 where it is not UTF-8."""
    data = path.read_bytes()
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")
