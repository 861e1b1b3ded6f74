"""GLContext: softpipe's GL state machine drawing with a real OpenGL instead.

GLContext is a :class:`softpipe.Context`: every state call (enable, stencil_func,
matrices, lights, material, colour, ...) is the Context's own, with its argument checks,
and only clearing, drawing and reading back are replaced. Those push the Context's state
(``self.ops``, ``self.raster``, the matrix stacks, ``self.lighting``) to GL right before
they act, so the same calls drawn by a Context and by a GLContext can be diffed.

Keeping GL's state the Context's: all the twin's GL work happens in one shared moderngl
context (:mod:`softpipe.gl.device`), whose own state cache knows nothing of the raw calls.
moderngl is used only for programs, uniforms, buffers and vertex arrays, whose calls
(``vao.render`` included: glUseProgram, glBindVertexArray, glDrawElements) set no
per-fragment or rasterization state; the framebuffer object is the twin's own and never
``use()``-d through moderngl. Every clear and draw first sets, with raw GL calls
(:mod:`softpipe.gl.calls`), the framebuffer binding and all of: viewport, depth range,
scissor, stencil, depth, blend, colour mask, culling, polygon offset, polygon mode,
and the capabilities softpipe lacks (dithering, sRGB, multisampling ...) off. Nothing
GL-side is assumed to persist between calls, so two GLContexts can be interleaved.
"""

from __future__ import annotations

import weakref
from collections.abc import Mapping

import numpy as np

from .. import constants as gl
from ..context import Context
from ..mesh import as_mesh
from ..validation import integer
from . import calls
from .device import shared_device
from .fixed_function import FIXED_FUNCTION_GLSL, fixed_function_attributes, lighting_uniforms
from .framebuffer import GLFramebuffer
from .program import GLSLProgram, set_uniforms, vertex_buffers
from .textures import bind_textures, check_textures, delete_textures

_GL_CAPABILITIES = (gl.DEPTH_TEST, gl.STENCIL_TEST, gl.BLEND, gl.CULL_FACE, gl.SCISSOR_TEST,
                    gl.POLYGON_OFFSET_FILL)
"""The capabilities a core profile has; LIGHTING, LIGHT0.. are uniforms of the shader."""


class GLContext(Context):
    """A :class:`softpipe.Context` whose clear, draw and read-back run on OpenGL
    (Mesa llvmpipe through EGL here); see the module docstring.

    The framebuffer is a GL framebuffer object: GL_RGBA8 colour (GL_RGBA32F with
    ``hdr=True``) and GL_DEPTH32F_STENCIL8 depth and stencil. Raises
    :class:`softpipe.gl.GLUnavailableError` where no GL context can be made.
    """

    framebuffer: GLFramebuffer

    def __init__(self, width: int, height: int, *, hdr: bool = False, resident: bool = False):
        """``resident=True`` keeps each drawn mesh object's vertex and index buffers on
        the GL side and reuses them when the same object is drawn again, as a GL program
        keeps its buffers (for ``python -m softpipe.bench``); only for meshes that are
        not changed in place after their first draw."""
        self._device = shared_device()
        self._resident: dict[int, tuple[weakref.ref, dict]] | None = {} if resident else None
        super().__init__(width, height, hdr=hdr)
        self.framebuffer = GLFramebuffer(self._device, self.width, self.height,
                                         self.framebuffer.hdr)
        # to GL's default clear values, what softpipe's new buffers hold
        self.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT | gl.STENCIL_BUFFER_BIT)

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
        with self._device.current() as g:
            g.glFinish()

    # -- GL state -------------------------------------------------------------------
    def _push_state(self, g: calls.GLFunctions) -> None:
        """Set all GL state the Context holds, with raw calls, on this framebuffer."""
        ops, raster = self.ops, self.raster
        g.glBindFramebuffer(calls.FRAMEBUFFER, self.framebuffer.fbo)
        for cap in calls.UNUSED_CAPABILITIES:
            g.glDisable(cap)
        for cap in _GL_CAPABILITIES:
            (g.glEnable if self.is_enabled(cap) else g.glDisable)(cap)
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
    def clear(self, mask: int) -> None:
        """glClear(mask), by GL: honours the scissor test and the write masks."""
        mask = integer("mask", mask)
        with self._device.current() as g:
            self._push_state(g)
            g.glClearColor(*self.clear_values["color"])
            g.glClearDepth(self.clear_values["depth"])
            g.glClearStencil(self.clear_values["stencil"])
            g.check("set-up of glClear")
            g.glClear(mask)
            if g.errors():             # the only error left: GL_INVALID_VALUE, unknown bits
                raise ValueError(f"mask: glClear({mask:#x}) gave GL_INVALID_VALUE; use "
                                 "COLOR_BUFFER_BIT, DEPTH_BUFFER_BIT and STENCIL_BUFFER_BIT")

    def trace_pixels(self, pixels) -> None:
        """Not in the twin: llvmpipe keeps no per-fragment record to build a history from."""
        raise NotImplementedError("trace_pixels: the GL twin has no pixel history; trace the "
                                  "same calls on a softpipe.Context")

    # -- drawing --------------------------------------------------------------------
    def draw(self, mesh, program: GLSLProgram | None = None,
             uniforms: Mapping[str, object] | None = None,
             textures: Mapping[str, object] | None = None, *, label: str | None = None) -> None:
        """Draw the triangles of ``mesh`` with GL (``label``, a draw's name in softpipe's
        pixel history, is ignored: GL draws are not traced).

        ``program=None`` is the fixed-function pipeline (GLSL of
        :mod:`softpipe.gl.fixed_function`); otherwise a :class:`GLSLProgram`, whose
        uniforms are set by name from the built-in ones and ``uniforms``, and each
        sampler uniform is bound to ``textures[name]`` (a :class:`softpipe.textures.
        Texture2D` for a sampler2D, a :class:`~softpipe.textures.CubeMap` for a
        samplerCube) with its texels, mip levels and sampler state
        (:mod:`softpipe.gl.textures`).
        """
        program = FIXED_FUNCTION_GLSL if program is None else program
        if not isinstance(program, GLSLProgram):
            raise TypeError(f"program: the GL twin runs GLSL; expected a softpipe.gl."
                            f"GLSLProgram or None, got {type(program).__name__}")
        source, mesh = mesh, as_mesh(mesh)
        values = self.draw_uniforms(uniforms)
        values = {**lighting_uniforms(values.pop("lighting")), **values}
        attributes = mesh.attributes()
        if program is FIXED_FUNCTION_GLSL:
            attributes = fixed_function_attributes(attributes, values["color"])
        with self._device.current() as g:
            ctx = self._device.ctx
            shader = self._device.compiled(program)
            textures = check_textures(shader, textures)
            set_uniforms(shader, values)
            if not len(mesh.triangles):
                return
            key = (program, None if "color" in mesh.attributes() else tuple(values["color"]))
            vertex_array = self._resident_array(source, key)
            if vertex_array is None:
                content = vertex_buffers(ctx, shader, attributes)
                indices = ctx.buffer(mesh.triangles.astype(np.uint32).tobytes())
                vao = ctx.vertex_array(shader, content, index_buffer=indices,
                                       index_element_size=4)
                vertex_array = (vao, indices, content)
            texture_names = []
            try:
                texture_names = bind_textures(g, shader, textures)
                self._push_state(g)
                vertex_array[0].render(ctx.TRIANGLES, vertices=vertex_array[1].size // 4)
                g.check("draw")
            finally:
                delete_textures(g, texture_names)
                if self._resident is None:
                    _release(vertex_array)
                else:
                    self._keep_array(source, key, vertex_array)

    def _resident_array(self, source, key):
        if self._resident is None or id(source) not in self._resident:
            return None
        reference, arrays = self._resident[id(source)]
        return arrays.get(key) if reference() is source else None

    def _keep_array(self, source, key, vertex_array) -> None:
        entry = self._resident.get(id(source))
        if entry is None or entry[0]() is not source:
            entry = (weakref.ref(source), {})
            self._resident[id(source)] = entry
        entry[1][key] = vertex_array

    # -- reading back ---------------------------------------------------------------
    def read_pixels(self) -> np.ndarray:
        """(H, W, 4) uint8, top row first (GL's rows flipped); an HDR buffer is
        converted by glReadPixels (clamped to [0, 1], rounded)."""
        return _top_first(self.framebuffer.read(calls.RGBA, calls.UNSIGNED_BYTE, np.uint8, 4))

    def read_pixels_float(self) -> np.ndarray:
        """(H, W, 4) float32, top row first: unorm8 values / 255, or the HDR values."""
        if self.framebuffer.hdr:
            return _top_first(self.framebuffer.read(calls.RGBA, calls.FLOAT, np.float32, 4))
        return self.read_pixels().astype(np.float32) / 255.0

    def read_depth(self) -> np.ndarray:
        """(H, W) float32 window depth, top row first."""
        depth = self.framebuffer.read(calls.DEPTH_COMPONENT, calls.FLOAT, np.float32, 1)
        return _top_first(depth[:, :, 0])

    def read_stencil(self) -> np.ndarray:
        """(H, W) uint8 stencil, top row first."""
        stencil = self.framebuffer.read(calls.STENCIL_INDEX, calls.UNSIGNED_BYTE, np.uint8, 1)
        return _top_first(stencil[:, :, 0])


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
