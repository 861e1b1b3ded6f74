"""High-dynamic-range image files: Radiance RGBE (``.hdr``) and OpenEXR (``.exr``), read
through OpenImageIO, the optional extra ``hdr`` (``pip install "softpipe[hdr]"``; why
this reader: docs/textures.md). Values stay float32, above 1 included.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path

import numpy as np

from .texture import MAX_TEXTURE_SIZE

HDR_SUFFIXES = (".hdr", ".exr")
"""The file name endings (any case) that :func:`read_hdr` reads instead of imageio."""

INSTALL_HINT = 'pip install "softpipe[hdr]"'


def is_hdr_file(path: str | PathLike) -> bool:
    """Whether ``path`` names a Radiance or OpenEXR file, by its ending."""
    return Path(path).suffix.lower() in HDR_SUFFIXES


def read_hdr(name: str, path: str | PathLike) -> np.ndarray:
    """The file's first (up to 4) channels as (H, W, C) float32, top row first (EXR:
    its data window); the size is checked against
    :data:`~softpipe.textures.texture.MAX_TEXTURE_SIZE` from the header, before any
    pixel is read. ImportError where OpenImageIO is missing, ValueError (naming
    ``name`` and the path, one line) where the file cannot be read."""
    try:
        import OpenImageIO as oiio
    except ImportError:
        raise ImportError(f"{name}: reading {path!s} (Radiance .hdr or OpenEXR .exr) needs "
                          f"OpenImageIO: {INSTALL_HINT}") from None
    image_input = oiio.ImageInput.open(str(path))
    if image_input is None:
        raise ValueError(f"{name}: cannot read {path!s}: {_first_line(oiio.geterror())}")
    try:
        spec = image_input.spec()
        if max(spec.width, spec.height) > MAX_TEXTURE_SIZE:
            raise ValueError(f"{name}: {path!s} is {spec.width}x{spec.height} pixels; a "
                             f"texture is at most {MAX_TEXTURE_SIZE} on a side "
                             "(MAX_TEXTURE_SIZE)")
        channels = min(spec.nchannels, 4)
        pixels = image_input.read_image(0, 0, 0, channels, "float")
        if pixels is None:
            raise ValueError(f"{name}: cannot read {path!s}: "
                             f"{_first_line(image_input.geterror())}")
    finally:
        image_input.close()
    return np.asarray(pixels, dtype=np.float32).reshape(spec.height, spec.width, channels)


def _first_line(text: str) -> str:
    return text.strip().splitlines()[0] if text.strip() else "unknown error"
