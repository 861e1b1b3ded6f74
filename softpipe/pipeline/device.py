"""Devices: what a :class:`softpipe.Context` draws with. The Context is the GL state
machine; a device owns a framebuffer and turns the Context's clears, draws and reads
into pixels. :class:`RasterDevice` is softpipe's own (this pipeline, NumPy and Numba);
:class:`softpipe.gl.GLDevice` draws the same calls with a real OpenGL.

A device is made by ``device(width, height, hdr, samples=S)`` and has:

- ``framebuffer``, ``stage_seconds`` (the last draw's time per stage, may be empty);
- ``can_trace``: whether it records pixel histories (``Context.trace_pixels``);
- ``clear(mask, values, state, trace)`` and ``draw(mesh, program, uniforms, textures,
  state, trace, label)``, with the :class:`~softpipe.pipeline.draw.DrawState` of the
  call and the :class:`~softpipe.pipeline.trace.PixelTrace` observing it (or None);
- ``read_color()``, ``read_color_float()`` (the resolve of a multisample buffer),
  ``read_depth()``, ``read_stencil()`` (sample 0) and ``read_samples(buffer)``, each
  top row first; ``finish()`` (glFinish) and ``release()`` (free what it holds now).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Protocol

import numpy as np

from ..fork_safety import check_not_forked
from ..mesh import Mesh
from ..programs.glsl import GLSLProgram
from ..programs.program import Program
from ..state import ClearValues
from .draw import DrawState, run_clear, run_draw
from .framebuffer import Framebuffer, to_unorm8
from .trace import PixelTrace

READ_BLOCK_PIXELS = 1 << 18
"""Pixels in each block of rows that reading back resolves, converts and flips at once:
4 MiB of float32 RGBA, so a read needs the image it returns and two or three such
blocks, not whole-buffer temporaries (a 16384 x 16384 read peaked at 10.4 GB with
them); big enough that the parallel resolve is started a few hundred times at most."""


class DeviceFramebuffer(Protocol):
    """What the Context reads of a device's framebuffer (each device has its own kind)."""

    width: int
    height: int
    hdr: bool
    samples: int


class Device(Protocol):
    """The calls a Context makes of its device (module docstring), for type checkers."""

    can_trace: bool
    stage_seconds: dict[str, float]

    @property
    def framebuffer(self) -> DeviceFramebuffer: ...

    def clear(self, mask: int, values: ClearValues, state: DrawState,
              trace: PixelTrace | None = None) -> None: ...

    def draw(self, mesh: Mesh, program: Program | GLSLProgram, uniforms: Mapping[str, object],
             textures: Mapping[str, object] | None, state: DrawState,
             trace: PixelTrace | None = None, label: str | None = None) -> None: ...

    def read_color(self) -> np.ndarray: ...

    def read_color_float(self) -> np.ndarray: ...

    def read_depth(self) -> np.ndarray: ...

    def read_stencil(self) -> np.ndarray: ...

    def read_samples(self, buffer: str) -> np.ndarray: ...

    def finish(self) -> None: ...

    def release(self) -> None: ...


class RasterDevice:
    """softpipe's pipeline and its framebuffer of NumPy arrays
    (:mod:`softpipe.pipeline.framebuffer`)."""

    can_trace = True

    def __init__(self, width: int, height: int, hdr: bool = False, *, samples: int = 1):
        self.framebuffer = Framebuffer(width, height, hdr, samples)
        self.stage_seconds: dict[str, float] = {}

    def clear(self, mask: int, values: ClearValues, state: DrawState,
              trace: PixelTrace | None = None) -> None:
        run_clear(self.framebuffer, mask, values, state, trace)

    def draw(self, mesh: Mesh, program: Program | GLSLProgram, uniforms: Mapping[str, object],
             textures: Mapping[str, object] | None, state: DrawState,
             trace: PixelTrace | None = None, label: str | None = None) -> None:
        if isinstance(program, GLSLProgram):
            raise TypeError("program: a bare GLSLProgram draws on the GL device only "
                            "(sp.Context(..., device=softpipe.gl.GLDevice)); softpipe's "
                            "pipeline needs a softpipe.Program")
        if not isinstance(program, Program):
            raise TypeError(f"program: expected a softpipe.Program, got {type(program).__name__}")
        check_not_forked()
        self.stage_seconds = run_draw(self.framebuffer, mesh, program, uniforms, textures,
                                      state, trace, label)

    def read_color(self) -> np.ndarray:
        """(H, W, 4) uint8, top row first, resolved; HDR values clamped and rounded."""
        check_not_forked()
        convert = to_unorm8 if self.framebuffer.hdr else _unchanged
        return _read_resolved(self.framebuffer, np.uint8, convert)

    def read_color_float(self) -> np.ndarray:
        """(H, W, 4) float32, top row first, resolved: unorm8 values / 255, or the HDR
        values."""
        check_not_forked()
        convert = _unchanged if self.framebuffer.hdr else _unorm8_to_float
        return _read_resolved(self.framebuffer, np.float32, convert)

    def read_depth(self) -> np.ndarray:
        """(H, W) float32 window depth, top row first (all 1.0 if never allocated);
        sample 0 of a multisample buffer."""
        return self._first_sample(self.framebuffer.depth, np.float32(1.0))

    def read_stencil(self) -> np.ndarray:
        """(H, W) uint8 stencil, top row first (all 0 if never allocated); sample 0 of a
        multisample buffer."""
        return self._first_sample(self.framebuffer.stencil, np.uint8(0))

    def _first_sample(self, stored: np.ndarray | None, cleared: np.generic) -> np.ndarray:
        """Sample 0 of each pixel of ``stored``, top row first, or ``cleared`` everywhere
        for a buffer never allocated; copied alone, not with the other samples."""
        fb = self.framebuffer
        if stored is None:
            return np.full((fb.height, fb.width), cleared)
        return np.ascontiguousarray((stored if fb.samples == 1 else stored[:, :, 0])[::-1])

    def read_samples(self, buffer: str) -> np.ndarray:
        """Every sample of "color" (H, W, S, 4), "depth" or "stencil" (H, W, S), top row
        first; depth and stencil as cleared to GL's defaults if never allocated."""
        fb = self.framebuffer
        if buffer == "color":
            stored = fb.color
        elif buffer == "depth":
            stored = fb.depth if fb.depth is not None else np.ones(fb.buffer_shape(), np.float32)
        else:
            stored = fb.stencil if fb.stencil is not None else np.zeros(fb.buffer_shape(), np.uint8)
        if fb.samples == 1:                     # the sample axis that one sample omits
            stored = stored[:, :, None]
        return np.ascontiguousarray(stored[::-1])

    def finish(self) -> None:
        """Nothing to wait for: every call has drawn when it returns."""

    def release(self) -> None:
        """Nothing to free before garbage collection."""


def _read_resolved(framebuffer: Framebuffer, dtype, convert) -> np.ndarray:
    """The resolved colour buffer as (H, W, 4) ``dtype``, top row first: ``convert`` of
    each block of :data:`READ_BLOCK_PIXELS` (rows bottom first), written flipped."""
    height = framebuffer.height
    image = np.empty((height, framebuffer.width, 4), dtype)
    step = max(1, READ_BLOCK_PIXELS // framebuffer.width)
    for bottom in range(0, height, step):
        top = min(bottom + step, height)
        block = convert(framebuffer.resolved_color(slice(bottom, top)))
        image[height - top:height - bottom] = block[::-1]
    return image


def _unchanged(block: np.ndarray) -> np.ndarray:
    return block


def _unorm8_to_float(block: np.ndarray) -> np.ndarray:
    """unorm8 values / 255, divided in float32."""
    return block / np.float32(255.0)
