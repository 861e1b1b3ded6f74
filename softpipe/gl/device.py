"""GLDevice: the device that draws a Context's calls with a real OpenGL (Mesa llvmpipe
through EGL here), so that the same calls drawn by softpipe and by GL can be diffed.

Every state call (enable, stencil_func, matrices, lights, material, colour, ...) is the
Context's own, with its argument checks; the device receives each clear and draw with
the call's :class:`~softpipe.pipeline.draw.DrawState` and pushes that state to GL right
before it acts. :class:`GLContext` is a Context made with this device.

Keeping GL's state the Context's: all GL work happens in one shared moderngl context
(:mod:`softpipe.gl.shared`), whose own state cache knows nothing of the raw calls.
moderngl is used only for programs, uniforms, buffers and vertex arrays, whose calls
(``vao.render`` included: glUseProgram, glBindVertexArray, glDrawElements) set no
per-fragment or rasterization state; the framebuffer object is the device's own and
never ``use()``-d through moderngl. Every clear and draw first sets, with raw GL calls
(:mod:`softpipe.gl.calls`), the framebuffer binding and all of: viewport, depth range,
scissor, stencil, depth, blend, colour mask, culling, polygon offset, polygon mode,
multisampling, and the capabilities softpipe lacks (dithering, sRGB, alpha to
coverage ...) off. Nothing
GL-side is assumed to persist between calls, so two GL devices can be interleaved.

Capabilities: the device draws any :class:`softpipe.programs.Program` that carries a GLSL half
(``program.glsl``: the lecture's programs do), a bare
:class:`~softpipe.programs.glsl.GLSLProgram`, or the fixed-function pipeline in GLSL; it
keeps no per-fragment record, so ``can_trace`` is False and ``Context.trace_pixels``
refuses; it does not time stages (``stage_seconds`` stays empty).
"""

from __future__ import annotations

import weakref
from collections.abc import Mapping
from functools import partial
from typing import Any

import numpy as np

from .. import constants as gl
from ..context import Context
from ..mesh import Mesh
from ..pipeline.draw import DrawState, draw_state
from ..programs.fixed_function import FIXED_FUNCTION
from ..programs.glsl import GLSLProgram
from ..programs.program import Program
from ..state import CLEAR_VALUES, ClearValues, FragmentOps, Rasterization
from . import calls
from .fixed_function import FIXED_FUNCTION_GLSL, fixed_function_attributes, lighting_uniforms
from .framebuffer import GLFramebuffer
from .program import set_uniforms, vertex_buffers
from .shared import shared_context
from .textures import bind_textures, check_textures, delete_textures


class GLDevice:
    """A GL framebuffer object and the calls that draw into it; see the module docstring.

    The framebuffer is GL_RGBA8 colour (GL_RGBA32F with ``hdr=True``) and
    GL_DEPTH32F_STENCIL8 depth and stencil, of ``samples`` samples per pixel, cleared to
    GL's defaults (what softpipe's new buffers hold). Raises
    :class:`softpipe.gl.GLUnavailableError` where no GL context can be made.

    ``resident=True`` keeps each drawn mesh object's vertex and index buffers on the GL
    side and reuses them when the same object is drawn again, as a GL program keeps its
    buffers (for ``python -m softpipe.bench``); only for meshes that are not changed in
    place after their first draw.
    """

    can_trace = False

    def __init__(self, width: int, height: int, hdr: bool = False, *, samples: int = 1,
                 resident: bool = False):
        self._shared = shared_context()
        self._resident: dict[int, tuple[weakref.ref, dict]] | None = {} if resident else None
        self.framebuffer = GLFramebuffer(self._shared, width, height, hdr, samples)
        self.stage_seconds: dict[str, float] = {}
        fresh = draw_state(FragmentOps(scissor=(0, 0, width, height)),
                           Rasterization(viewport=(0, 0, width, height)), width, height)
        self.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT | gl.STENCIL_BUFFER_BIT,
                   CLEAR_VALUES, fresh)

    def release(self) -> None:
        """Delete the GL framebuffer and resident buffers now (otherwise done when this
        is garbage collected)."""
        self.framebuffer.release()
        for _, arrays in (self._resident or {}).values():
            for vertex_array in arrays.values():
                _release(vertex_array)
        self._resident = {} if self._resident is not None else None

    def finish(self) -> None:
        """glFinish: wait until GL has drawn everything (for timing)."""
        with self._shared.current() as g:
            g.glFinish()

    # -- GL state -------------------------------------------------------------------
    def _push_state(self, g: calls.GLFunctions, state: DrawState) -> None:
        """Set all GL state of the snapshot, with raw calls, on this framebuffer."""
        ops, raster = state.ops, state.raster
        g.glBindFramebuffer(calls.FRAMEBUFFER, self.framebuffer.fbo)
        for cap in calls.UNUSED_CAPABILITIES:
            g.glDisable(cap)
        for cap, on in ((gl.DEPTH_TEST, ops.depth_test), (gl.STENCIL_TEST, ops.stencil_test),
                        (gl.BLEND, ops.blend), (gl.SCISSOR_TEST, ops.scissor_test),
                        (gl.CULL_FACE, raster.cull_face_enabled),
                        (gl.POLYGON_OFFSET_FILL, raster.polygon_offset_fill),
                        (gl.MULTISAMPLE, raster.multisample)):
            (g.glEnable if on else g.glDisable)(cap)
        g.glViewport(*raster.viewport)
        g.glDepthRange(*raster.depth_range)
        g.glScissor(*ops.scissor)
        g.glStencilFunc(ops.stencil_func, ops.stencil_ref, ops.stencil_value_mask)
        g.glStencilOp(ops.stencil_fail, ops.stencil_depth_fail, ops.stencil_depth_pass)
        g.glStencilMask(ops.stencil_write_mask)
        g.glDepthFunc(ops.depth_func)
        g.glDepthMask(ops.depth_mask)
        g.glBlendFuncSeparate(ops.blend_src_rgb, ops.blend_dst_rgb,
                              ops.blend_src_alpha, ops.blend_dst_alpha)
        g.glBlendEquationSeparate(calls.FUNC_ADD, calls.FUNC_ADD)
        g.glBlendColor(*ops.blend_color)
        g.glColorMask(*ops.color_mask)
        g.glCullFace(raster.cull_face)
        g.glFrontFace(raster.front_face)
        g.glPolygonMode(gl.FRONT_AND_BACK, calls.FILL)
        g.glPolygonOffset(raster.polygon_offset_factor, raster.polygon_offset_units)

    # -- clearing -------------------------------------------------------------------
    def clear(self, mask: int, values: ClearValues, state: DrawState,
              trace=None) -> None:
        """glClear(mask), by GL: honours the scissor test and the write masks."""
        with self._shared.current() as g:
            self._push_state(g, state)
            g.glClearColor(*values["color"])
            g.glClearDepth(values["depth"])
            g.glClearStencil(values["stencil"])
            g.check("set-up of glClear")
            g.glClear(mask)
            g.check("glClear")

    # -- drawing --------------------------------------------------------------------
    def draw(self, mesh: Mesh, program, uniforms: Mapping[str, object],
             textures: Mapping[str, object] | None, state: DrawState, trace=None,
             label: str | None = None) -> None:
        """Draw the triangles of ``mesh`` with GL (``label``, a draw's name in a pixel
        history, is not used: GL draws are not traced).

        ``program`` is :data:`~softpipe.programs.FIXED_FUNCTION` (drawn by the GLSL of
        :mod:`softpipe.gl.fixed_function`), a :class:`softpipe.programs.Program` with a GLSL half,
        or a :class:`GLSLProgram`. Its uniforms are set by name from ``uniforms``, and
        each sampler uniform is bound to ``textures[name]`` (a :class:`~softpipe.textures.Texture2D`
        for a sampler2D, a :class:`~softpipe.textures.CubeMap` for a
        samplerCube) with its texels, mip levels and sampler state
        (:mod:`softpipe.gl.textures`).
        """
        shaders = _glsl_of(program)
        values: dict[str, Any] = dict(uniforms)    # checked by set_uniforms
        values = {**lighting_uniforms(values.pop("lighting")), **values}
        attributes = mesh.attributes()
        if shaders is FIXED_FUNCTION_GLSL:
            attributes = fixed_function_attributes(attributes, values["color"])
        with self._shared.current() as g:
            ctx = self._shared.ctx
            shader = self._shared.compiled(shaders)
            textures = check_textures(shader, textures)
            set_uniforms(shader, values)
            if not len(mesh.triangles):
                return
            key = (shaders, None if "color" in mesh.attributes() else tuple(values["color"]))
            vertex_array = self._resident_array(mesh, key)
            if vertex_array is None:
                content = vertex_buffers(ctx, shader, attributes)
                indices = ctx.buffer(mesh.triangles.astype(np.uint32).tobytes())
                vao = ctx.vertex_array(shader, content, index_buffer=indices,
                                       index_element_size=4)
                vertex_array = (vao, indices, content)
            texture_names = []
            try:
                texture_names = bind_textures(g, shader, textures)
                self._push_state(g, state)
                vertex_array[0].render(ctx.TRIANGLES, vertices=vertex_array[1].size // 4)
                g.check("draw")
            finally:
                delete_textures(g, texture_names)
                if self._resident is None:
                    _release(vertex_array)
                else:
                    self._keep_array(mesh, key, vertex_array)

    def _resident_array(self, source, key):
        if self._resident is None or id(source) not in self._resident:
            return None
        reference, arrays = self._resident[id(source)]
        return arrays.get(key) if reference() is source else None

    def _keep_array(self, source, key, vertex_array) -> None:
        assert self._resident is not None            # called only for a resident device
        entry = self._resident.get(id(source))
        if entry is None or entry[0]() is not source:
            entry = (weakref.ref(source), {})
            self._resident[id(source)] = entry
        entry[1][key] = vertex_array

    # -- reading back ---------------------------------------------------------------
    def read_color(self) -> np.ndarray:
        """(H, W, 4) uint8, top row first (GL's rows flipped); an HDR buffer is
        converted by glReadPixels (clamped to [0, 1], rounded)."""
        return _top_first(self.framebuffer.read(calls.RGBA, calls.UNSIGNED_BYTE, np.uint8, 4))

    def read_color_float(self) -> np.ndarray:
        """(H, W, 4) float32, top row first: unorm8 values / 255, or the HDR values."""
        if self.framebuffer.hdr:
            return _top_first(self.framebuffer.read(calls.RGBA, calls.FLOAT, np.float32, 4))
        return self.read_color().astype(np.float32) / 255.0

    def read_depth(self) -> np.ndarray:
        """(H, W) float32 window depth, top row first (of a multisample buffer, the
        sample glBlitFramebuffer picks)."""
        depth = self.framebuffer.read(calls.DEPTH_COMPONENT, calls.FLOAT, np.float32, 1)
        return _top_first(depth[:, :, 0])

    def read_stencil(self) -> np.ndarray:
        """(H, W) uint8 stencil, top row first (of a multisample buffer, as read_depth)."""
        stencil = self.framebuffer.read(calls.STENCIL_INDEX, calls.UNSIGNED_BYTE, np.uint8, 1)
        return _top_first(stencil[:, :, 0])

    def read_samples(self, buffer: str) -> np.ndarray:
        """Every colour sample, (H, W, S, 4), top row first; depth and stencil samples
        are not read back (NotImplementedError)."""
        if buffer != "color":
            raise NotImplementedError(f"buffer: the GL device reads back colour samples "
                                      f"only, not {buffer!r}")
        if self.framebuffer.samples == 1:
            return self.read_color()[:, :, None]
        return _top_first(self.framebuffer.read_samples())


class GLContext(Context):
    """``Context(width, height, hdr=hdr, samples=samples, device=GLDevice)``: softpipe's
    GL state machine drawing with OpenGL. ``resident`` is :class:`GLDevice`'s."""

    def __init__(self, width: int, height: int, *, hdr: bool = False, samples: int = 1,
                 resident: bool = False):
        super().__init__(width, height, hdr=hdr, samples=samples,
                         device=partial(GLDevice, resident=resident))


def _glsl_of(program) -> GLSLProgram:
    """The GLSL the device runs for ``program``, or TypeError naming it."""
    if program is FIXED_FUNCTION:
        return FIXED_FUNCTION_GLSL
    if isinstance(program, GLSLProgram):
        return program
    if isinstance(program, Program):
        if program.glsl is None:
            raise TypeError(f"program: {program.fragment.name} has no GLSL half "
                            "(Program(..., glsl=GLSLProgram(vertex, fragment))) for the GL "
                            "device to draw")
        return program.glsl
    raise TypeError(f"program: expected a softpipe.Program, a GLSLProgram or None, "
                    f"got {type(program).__name__}")


def _top_first(rows: np.ndarray) -> np.ndarray:
    """GL's rows (bottom first) as an image, top row first."""
    return np.ascontiguousarray(rows[::-1])


def _release(vertex_array) -> None:
    """Delete a (vertex array, index buffer, vertex buffers) triple's GL objects."""
    vao, indices, content = vertex_array
    vao.release()
    indices.release()
    for buffer, _, _ in content:
        buffer.release()
