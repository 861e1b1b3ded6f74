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

import numpy as np

from ..fork_safety import check_not_forked
from ..mesh import Mesh
from ..programs.program import Program
from .draw import DrawState, run_clear, run_draw
from .framebuffer import Framebuffer, to_unorm8
from .trace import PixelTrace


class RasterDevice:
    """softpipe's pipeline and its framebuffer of NumPy arrays (:mod:`.framebuffer`)."""

    can_trace = True

    def __init__(self, width: int, height: int, hdr: bool = False, *, samples: int = 1):
        self.framebuffer = Framebuffer(width, height, hdr, samples)
        self.stage_seconds: dict[str, float] = {}

    def clear(self, mask: int, values: Mapping[str, object], state: DrawState,
              trace: PixelTrace | None = None) -> None:
        run_clear(self.framebuffer, mask, values, state, trace)

    def draw(self, mesh: Mesh, program: Program, uniforms: Mapping[str, object],
             textures: Mapping[str, object] | None, state: DrawState,
             trace: PixelTrace | None = None, label: str | None = None) -> None:
        if not isinstance(program, Program):
            raise TypeError(f"program: expected a softpipe.Program, got {type(program).__name__}")
        check_not_forked()
        self.stage_seconds = run_draw(self.framebuffer, mesh, program, uniforms, textures,
                                      state, trace, label)

    def read_color(self) -> np.ndarray:
        """(H, W, 4) uint8, top row first, resolved; HDR values clamped and rounded."""
        check_not_forked()
        color = self.framebuffer.resolved_color()
        if self.framebuffer.hdr:
            color = to_unorm8(color)
        return np.ascontiguousarray(color[::-1])

    def read_color_float(self) -> np.ndarray:
        """(H, W, 4) float32, top row first, resolved: unorm8 values / 255, or the HDR
        values."""
        check_not_forked()
        color = self.framebuffer.resolved_color()
        color = color if self.framebuffer.hdr else color.astype(np.float32) / 255.0
        return np.ascontiguousarray(color[::-1])

    def read_depth(self) -> np.ndarray:
        """(H, W) float32 window depth, top row first (all 1.0 if never allocated);
        sample 0 of a multisample buffer."""
        return self.read_samples("depth")[:, :, 0]

    def read_stencil(self) -> np.ndarray:
        """(H, W) uint8 stencil, top row first (all 0 if never allocated); sample 0 of a
        multisample buffer."""
        return self.read_samples("stencil")[:, :, 0]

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
