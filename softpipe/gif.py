"""An animated GIF written a frame at a time, so an animation needs the memory of one
frame, not of all of them.

imageio's and Pillow's GIF writers keep every frame until the file is closed (Pillow
compares each frame with the last before it writes any), so 360 frames of 16384 x 16384
would need 360 frames of memory. :class:`GifWriter` quantizes each frame as Pillow's
writer does (an adaptive palette of up to 256 colours), writes it with its own colour
table (GIF89a's local colour table) as soon as the next frame differs, and merges
consecutive identical frames into one of their summed duration, as Pillow does.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from .validation import integer

_LONGEST = 0xFFFF
"""The longest delay of a frame, in hundredths of a second (16 bits)."""


class GifWriter:
    """An animated GIF at ``path``: ``append`` each (H, W, 3) uint8 frame, then
    ``close`` (or use it as a context manager). Every frame shows for ``duration_ms``
    (rounded to GIF's hundredths of a second); ``loop`` 0 repeats forever."""

    def __init__(self, path: str | Path, duration_ms: int, loop: int = 0):
        self._centiseconds = round(integer("duration_ms", duration_ms, 10) / 10)
        if self._centiseconds > _LONGEST:
            raise ValueError(f"duration_ms: at most {_LONGEST * 10}, got {duration_ms}")
        self._loop = integer("loop", loop, 0)
        self._file = open(path, "wb")
        self._size: tuple[int, int] | None = None
        self._pending: bytes | None = None         # the last frame, until the next differs
        self._pending_centiseconds = 0

    def append(self, frame: np.ndarray) -> None:
        """Quantize ``frame`` and write the frame before it, unless the two are equal."""
        from PIL import GifImagePlugin, Image  # here, not at import: 0.1 s of every start
        frame = np.ascontiguousarray(frame)
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise ValueError(f"frame: expected an (H, W, 3) uint8 array, got {frame.dtype} "
                             f"{frame.shape}")
        image = Image.fromarray(frame).convert("P", palette=Image.Palette.ADAPTIVE)
        if self._size is None:
            self._size = image.size
            self._file.write(b"GIF89a" + struct.pack("<HHBBB", *image.size, 0, 0, 0)
                             + b"!\xff\x0bNETSCAPE2.0\x03\x01"
                             + struct.pack("<H", self._loop) + b"\0")
        elif image.size != self._size:
            raise ValueError(f"frame: expected {self._size[0]}x{self._size[1]} as the first, "
                             f"got {image.size[0]}x{image.size[1]}")
        data = b"".join(GifImagePlugin.getdata(image, include_color_table=True))
        if data == self._pending and self._pending_centiseconds + self._centiseconds <= _LONGEST:
            self._pending_centiseconds += self._centiseconds
            return
        self._write_pending()
        self._pending, self._pending_centiseconds = data, self._centiseconds

    def close(self) -> None:
        """Write the last frame and the trailer, and close the file."""
        if not self._file.closed:
            self._write_pending()
            self._file.write(b";")
            self._file.close()

    def _write_pending(self) -> None:
        """The pending frame after its graphic control extension (its delay)."""
        if self._pending is not None:
            self._file.write(b"!\xf9\x04\0" + struct.pack("<H", self._pending_centiseconds)
                             + b"\0\0" + self._pending)

    def __enter__(self) -> GifWriter:
        return self

    def __exit__(self, *exc_info) -> None:
        if exc_info[0] is None:
            self.close()
        else:
            self._file.close()
