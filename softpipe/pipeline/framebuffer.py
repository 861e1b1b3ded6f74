"""The framebuffer: colour, depth and stencil buffers, rows in GL's window order.

Row 0 of every array is the *bottom* row of the window (GL's lower-left origin), so the
fragment loop writes ``color[y, x]`` with GL's y; the read-back functions of the Context
flip once, at the boundary, to give images with the top row first.

- colour: (H, W, 4) uint8, unsigned-normalized like GL_RGBA8 (fragment colours are
  clamped to [0, 1] and rounded), or float32 with ``hdr=True`` (no clamping);
- depth: (H, W) float32 (a floating-point depth buffer, GL_DEPTH_COMPONENT32F);
- stencil: (H, W) uint8 (GL_STENCIL_INDEX8).

With ``samples`` S > 1 (a multisample framebuffer) each buffer holds S values per pixel,
on an axis after the pixel's: colour (H, W, S, 4), depth and stencil (H, W, S), so a
pixel's samples lie together. ``Framebuffer.resolved_color`` is GL's resolve, the
average of a pixel's samples.

Depth and stencil are allocated the first time something uses them (a clear or an
enabled test), so a scene that never uses the stencil buffer never has one. GL leaves
the contents of a buffer undefined until it is cleared; softpipe's start as a clear to
GL's default clear values (depth 1, stencil 0, colour 0) would leave them.
"""

from __future__ import annotations

import os

import numpy as np
from numba import njit, prange


def framebuffer_bytes(width: int, height: int, hdr: bool, samples: int) -> int:
    """Bytes of colour (4 or, HDR, 16 per sample), depth (4) and stencil (1) of a
    ``width`` x ``height`` framebuffer of ``samples`` samples per pixel."""
    return width * height * samples * ((16 if hdr else 4) + 4 + 1)


def physical_memory() -> int | None:
    """This machine's physical memory in bytes, or None where the OS does not say."""
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        return None


class Framebuffer:
    """The colour, depth and stencil buffers of one framebuffer as NumPy arrays, the
    bottom row first (GL's window order)."""

    def __init__(self, width: int, height: int, hdr: bool = False, samples: int = 1):
        self.width, self.height, self.hdr, self.samples = width, height, hdr, samples
        self.color = np.zeros(self.buffer_shape(4), dtype=np.float32 if hdr else np.uint8)
        self.depth: np.ndarray | None = None
        self.stencil: np.ndarray | None = None

    def buffer_shape(self, *channels: int) -> tuple[int, ...]:
        """(H, W, channels...) with one sample per pixel, (H, W, S, channels...) with S."""
        per_sample = (self.samples,) if self.samples > 1 else ()
        return (self.height, self.width, *per_sample, *channels)

    def ensure_depth(self) -> np.ndarray:
        if self.depth is None:
            self.depth = np.ones(self.buffer_shape(), dtype=np.float32)
        return self.depth

    def ensure_stencil(self) -> np.ndarray:
        if self.stencil is None:
            self.stencil = np.zeros(self.buffer_shape(), dtype=np.uint8)
        return self.stencil

    def resolved_color(self, rows: slice = slice(None)) -> np.ndarray:
        """(H, W, 4) of ``rows`` (default all), rows bottom first: the colour buffer
        itself with one sample, else the resolve of glBlitFramebuffer: each pixel the
        average of its samples, rounded half to even to 8 bits (float32 for HDR)."""
        color = self.color[rows]
        if self.samples == 1:
            return color
        if self.hdr:
            return color.mean(axis=2, dtype=np.float32)
        resolved = np.empty((len(color), self.width, 4), dtype=np.uint8)
        _resolve_unorm8(color, resolved, self.samples.bit_length() - 1)
        return resolved

    def encode_color(self, rgba) -> np.ndarray:
        """A float RGBA as the colour buffer stores it (rounded to unorm8 unless HDR)."""
        rgba = np.asarray(rgba, dtype=np.float64)
        return rgba.astype(np.float32) if self.hdr else to_unorm8(rgba)

    def clear_color(self, rgba, channel_mask, region) -> None:
        """glClear's colour part: the masked channels of ``region`` (rows, cols slices)."""
        value = self.encode_color(rgba)
        if all(channel_mask):
            # One materialized row broadcast over the rows: NumPy is ~30x slower
            # broadcasting the 4 values over both image axes.
            row = np.tile(value, self.buffer_shape(1)[1:])
            self.color[region] = row[region[1]]
            return
        for channel in range(4):
            if channel_mask[channel]:
                self.color[region[0], region[1], ..., channel] = value[channel]

    def clear_depth(self, value: float, region) -> None:
        self.ensure_depth()[region] = np.float32(value)

    def clear_stencil(self, value: int, write_mask: int, region) -> None:
        stencil = self.ensure_stencil()
        keep, write = np.uint8(~write_mask & 0xFF), np.uint8(value & write_mask & 0xFF)
        stencil[region] = (stencil[region] & keep) | write


def to_unorm8(values: np.ndarray) -> np.ndarray:
    """Floats as 8-bit unsigned-normalized values: clamped to [0, 1], times 255, rounded
    half to even; NaN becomes 0 (as ``softpipe.pipeline.fragment_ops.to_unorm8``).
    One copy of ``values`` is made and worked on in place: fmax and fmin clamp and take
    the number over a NaN, with no masks of NaNs and infinities (nan_to_num's)."""
    scaled = np.fmax(values, 0.0)
    np.fmin(scaled, 1.0, out=scaled)
    scaled *= 255.0
    return np.rint(scaled, out=scaled).astype(np.uint8)


@njit(cache=True, parallel=True)
def _resolve_unorm8(color, out, shift):
    """out[y, x, c] = the mean of color[y, x, :, c] over its 2^shift samples, rounded half
    to even, in integers: q = (total + S/2 - 1 + (total / S is odd)) / S. Summed a row at
    a time in uint16 (at most 16 x 255), which LLVM vectorizes: NumPy's reduction over the
    sample axis measured 12x slower at 1024 x 768."""
    height, width, samples = color.shape[0], color.shape[1], color.shape[2]
    half = (1 << shift) // 2
    for y in prange(height):
        total = np.zeros((width, 4), dtype=np.uint16)
        for x in range(width):
            for s in range(samples):
                for c in range(4):
                    total[x, c] += color[y, x, s, c]
        for x in range(width):
            for c in range(4):
                t = total[x, c]
                out[y, x, c] = (t + half - 1 + ((t >> shift) & 1)) >> shift
