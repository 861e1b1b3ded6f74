"""Animations written a frame at a time, so an animation needs the memory of one frame,
not of all of them: GIF, animated WebP and APNG (each frame encoded by Pillow, the file
around the frames written here), and MP4 (H.264 through imageio-ffmpeg, the extra
``mp4``). :data:`WRITERS` names the writer of each file extension.

Pillow's own animation writers keep every frame until the file is closed (its GIF and
APNG writers compare each frame with the last before they write any, its WebP writer
makes a list of them), so 360 frames of 16384 x 16384 would need 360 frames of memory.
Here each frame is encoded on its own as Pillow encodes a still image (a GIF frame
quantized to an adaptive palette of up to 256 colours with its own colour table, a
lossless WebP bitstream, PNG image data) and written in its container's animation
chunks as soon as the next frame differs; consecutive identical frames become one frame
of their summed duration, as Pillow does.
"""

from __future__ import annotations

import importlib.util
import io
import struct
import zlib
from collections.abc import Generator
from pathlib import Path

import numpy as np

from .validation import integer


def _checked(frame: np.ndarray, size: tuple[int, int] | None) -> np.ndarray:
    """``frame`` as a contiguous (H, W, 3) uint8 array of ``size`` (W, H) when given."""
    frame = np.ascontiguousarray(frame)
    if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
        raise ValueError(f"frame: expected an (H, W, 3) uint8 array, got {frame.dtype} "
                         f"{frame.shape}")
    if size is not None and (frame.shape[1], frame.shape[0]) != size:
        raise ValueError(f"frame: expected {size[0]}x{size[1]} as the first, "
                         f"got {frame.shape[1]}x{frame.shape[0]}")
    return frame


class AnimationWriter:
    """An animation at ``path``: ``append`` each (H, W, 3) uint8 frame, then ``close``
    (or use it as a context manager; an error in the block closes the file unfinished).
    Every frame shows for ``duration_ms``; ``loop`` 0 repeats forever.

    A format is ``_encode`` (a frame's bytes in the file's terms), ``_start``
    (the header, from the first frame's size) and ``_write`` (one frame shown
    ``count`` times as long), then ``_finish`` (the trailer); the frame's delay in
    the format's unit is ``_delay`` and the longest it holds ``_LONGEST``."""

    _UNIT_MS = 1
    _LONGEST = 0xFFFF

    def __init__(self, path: str | Path, duration_ms: int, loop: int = 0):
        duration_ms = integer("duration_ms", duration_ms, 10)
        self._delay = round(duration_ms / self._UNIT_MS)
        if self._delay > self._LONGEST:
            raise ValueError(f"duration_ms: at most {self._LONGEST * self._UNIT_MS}, "
                             f"got {duration_ms}")
        self._loop = integer("loop", loop, 0)
        self._file = open(path, "wb")
        self._size: tuple[int, int] | None = None
        self._pending: bytes | None = None         # the last frame, until the next differs
        self._count = 0

    def append(self, frame: np.ndarray) -> None:
        """Encode ``frame`` and write the frame before it, unless the two are equal."""
        frame = _checked(frame, self._size)
        data = self._encode(frame)
        if self._size is None:
            self._size = (frame.shape[1], frame.shape[0])
            self._start(*self._size)
        if data == self._pending and (self._count + 1) * self._delay <= self._LONGEST:
            self._count += 1
            return
        self._write_pending()
        self._pending, self._count = data, 1

    def close(self) -> None:
        """Write the last frame and the trailer, and close the file."""
        if not self._file.closed:
            self._write_pending()
            self._finish()
            self._file.close()

    def _write_pending(self) -> None:
        if self._pending is not None:
            self._write(self._pending, self._count)

    def _encode(self, frame: np.ndarray) -> bytes:
        raise NotImplementedError

    def _start(self, width: int, height: int) -> None:
        raise NotImplementedError

    def _write(self, data: bytes, count: int) -> None:
        raise NotImplementedError

    def _finish(self) -> None:
        raise NotImplementedError

    def __enter__(self) -> AnimationWriter:
        return self

    def __exit__(self, *exc_info) -> None:
        if exc_info[0] is None:
            self.close()
        else:
            self._file.close()


class GifWriter(AnimationWriter):
    """An animated GIF (GIF89a): each frame quantized to an adaptive palette of up to
    256 colours, as Pillow's writer does, with its own (local) colour table; delays in
    hundredths of a second."""

    _UNIT_MS = 10

    def _encode(self, frame: np.ndarray) -> bytes:
        from PIL import GifImagePlugin, Image  # here, not at import: 0.1 s of every start
        image = Image.fromarray(frame).convert("P", palette=Image.Palette.ADAPTIVE)
        return b"".join(GifImagePlugin.getdata(image, include_color_table=True))

    def _start(self, width: int, height: int) -> None:
        self._file.write(b"GIF89a" + struct.pack("<HHBBB", width, height, 0, 0, 0)
                         + b"!\xff\x0bNETSCAPE2.0\x03\x01" + struct.pack("<H", self._loop)
                         + b"\0")

    def _write(self, data: bytes, count: int) -> None:
        """The frame after its graphic control extension (its delay)."""
        self._file.write(b"!\xf9\x04\0" + struct.pack("<H", count * self._delay) + b"\0\0"
                         + data)

    def _finish(self) -> None:
        self._file.write(b";")


def _riff_chunks(data: bytes, start: int):
    """(type, payload) of each chunk of a RIFF file from byte ``start`` (a 4-byte type,
    a little-endian size, the payload padded to an even length)."""
    while start < len(data):
        size = struct.unpack_from("<I", data, start + 4)[0]
        yield data[start:start + 4], data[start + 8:start + 8 + size]
        start += 8 + size + (size & 1)


def _png_chunks(data: bytes):
    """(type, payload) of each chunk of a PNG file (a big-endian size, the type, the
    payload, its CRC)."""
    start = 8
    while start < len(data):
        size, kind = struct.unpack_from(">I4s", data, start)
        yield kind, data[start + 8:start + 8 + size]
        start += 12 + size


class WebPWriter(AnimationWriter):
    """An animated WebP: each frame a lossless WebP bitstream (VP8L) encoded by Pillow
    (exact colours), in the container's ANMF chunks; delays in milliseconds."""

    _LONGEST = 0xFFFFFF

    def _encode(self, frame: np.ndarray) -> bytes:
        from PIL import Image
        still = io.BytesIO()
        # effort 1 of 6, quality 50: on the dispersion demo's frames 47 ms a frame and
        # 0.76 MB for 24 of 320 x 240; Pillow's default (4, 80) took 4x as long for 8 %
        # less, 0 (the fastest) 10 ms for 28 % more
        Image.fromarray(frame).save(still, "WEBP", lossless=True, quality=50, method=1)
        return b"".join(_riff(kind, payload)
                        for kind, payload in _riff_chunks(still.getvalue(), 12)
                        if kind in (b"ALPH", b"VP8 ", b"VP8L"))

    def _start(self, width: int, height: int) -> None:
        self._width, self._height = width, height
        canvas = _uint24(width - 1) + _uint24(height - 1)
        self._file.write(b"RIFF\0\0\0\0WEBP"                      # size written at the end
                         + _riff(b"VP8X", b"\x02\0\0\0" + canvas)  # flags: animation
                         + _riff(b"ANIM", b"\0\0\0\0" + struct.pack("<H", self._loop)))

    def _write(self, data: bytes, count: int) -> None:
        """The frame at (0, 0), the whole canvas, not blended with the one before."""
        header = (_uint24(0) + _uint24(0) + _uint24(self._width - 1)
                  + _uint24(self._height - 1) + _uint24(count * self._delay) + b"\x02")
        self._file.write(_riff(b"ANMF", header + data))

    def _finish(self) -> None:
        size = self._file.tell() - 8
        self._file.seek(4)
        self._file.write(struct.pack("<I", size))


def _uint24(value: int) -> bytes:
    return struct.pack("<I", value)[:3]


def _riff(kind: bytes, payload: bytes) -> bytes:
    return kind + struct.pack("<I", len(payload)) + payload + b"\0" * (len(payload) & 1)


class ApngWriter(AnimationWriter):
    """An animated PNG (APNG): each frame's image data encoded by Pillow as a PNG's,
    the first as the IDAT every PNG reader shows, the others as fdAT chunks; delays in
    milliseconds (delay_den 1000). The frame count in acTL is written at the end."""

    def _encode(self, frame: np.ndarray) -> bytes:
        from PIL import Image
        still = io.BytesIO()
        Image.fromarray(frame).save(still, "PNG")
        return b"".join(payload for kind, payload in _png_chunks(still.getvalue())
                        if kind == b"IDAT")

    def _start(self, width: int, height: int) -> None:
        self._width, self._height = width, height
        self._sequence = self._frames = 0
        self._file.write(b"\x89PNG\r\n\x1a\n"
                         + _png(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)))
        self._frame_count_at = self._file.tell()
        self._file.write(_png(b"acTL", struct.pack(">II", 0, self._loop)))

    def _write(self, data: bytes, count: int) -> None:
        control = struct.pack(">IIIIIHHBB", self._sequence, self._width, self._height, 0, 0,
                              count * self._delay, 1000, 0, 0)
        if self._frames == 0:
            self._file.write(_png(b"fcTL", control) + _png(b"IDAT", data))
            self._sequence += 1
        else:
            self._file.write(_png(b"fcTL", control)
                             + _png(b"fdAT", struct.pack(">I", self._sequence + 1) + data))
            self._sequence += 2
        self._frames += 1

    def _finish(self) -> None:
        self._file.write(_png(b"IEND", b""))
        self._file.seek(self._frame_count_at)
        self._file.write(_png(b"acTL", struct.pack(">II", self._frames, self._loop)))


def _png(kind: bytes, payload: bytes) -> bytes:
    return (struct.pack(">I", len(payload)) + kind + payload
            + struct.pack(">I", zlib.crc32(kind + payload)))


class Mp4Writer:
    """An H.264 MP4 (yuv420p, what browsers and players show) written by the ffmpeg that
    imageio-ffmpeg ships (the extra ``mp4``): frames are piped to ffmpeg as they come, at
    1000 / ``duration_ms`` frames a second. The width and height must be even (4:2:0
    chroma covers 2 x 2 pixels). ``append`` and ``close`` as :class:`AnimationWriter`."""

    QUALITY = 7
    """imageio-ffmpeg's quality 0..10; 7 is x264's constant rate factor 15 (its default
    is 23; 0 would be lossless)."""

    def __init__(self, path: str | Path, duration_ms: int):
        import imageio_ffmpeg  # the extra mp4
        self._fps = 1000.0 / integer("duration_ms", duration_ms, 10)
        self._path = str(path)
        self._size: tuple[int, int] | None = None
        self._frames: Generator[None, np.ndarray | None, None] | None = None
        self._write_frames = imageio_ffmpeg.write_frames

    def append(self, frame: np.ndarray) -> None:
        frame = _checked(frame, self._size)
        if self._frames is None:
            self._size = (frame.shape[1], frame.shape[0])
            if self._size[0] % 2 or self._size[1] % 2:
                raise ValueError(f"frame: MP4 needs an even width and height, got "
                                 f"{self._size[0]}x{self._size[1]}")
            self._frames = self._write_frames(self._path, self._size, fps=self._fps,
                                              codec="libx264", quality=self.QUALITY,
                                              macro_block_size=1, ffmpeg_log_level="error")
            self._frames.send(None)
        self._frames.send(frame)

    def close(self) -> None:
        """Let ffmpeg finish the file."""
        if self._frames is not None:
            self._frames.close()
            self._frames = None

    def __enter__(self) -> Mp4Writer:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()                 # after an error too: the caller removes the file


def missing(suffix: str) -> str | None:
    """What writing animations ending in ``suffix`` needs that is not installed, as a
    sentence, or None: MP4 needs imageio-ffmpeg (the extra ``mp4``), WebP a Pillow built
    with libwebp (its wheels are)."""
    if suffix == ".mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        return "MP4 needs imageio-ffmpeg: pip install 'softpipe[mp4]'"
    if suffix == ".webp":
        from PIL import features
        if not features.check("webp"):
            return "WebP needs a Pillow built with libwebp, as Pillow's wheels are"
    return None


WRITERS = {".gif": GifWriter, ".webp": WebPWriter, ".apng": ApngWriter, ".mp4": Mp4Writer}
"""The animation writer of each file extension."""
