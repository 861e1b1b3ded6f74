"""The twin's framebuffer: a framebuffer object made with raw GL.

- colour: GL_RGBA8, or GL_RGBA32F with ``hdr=True`` (softpipe's uint8 / float32 buffer);
- depth and stencil: one GL_DEPTH32F_STENCIL8 renderbuffer, a float32 depth buffer like
  softpipe's (GL_DEPTH_COMPONENT32F) and 8 stencil bits.

With ``samples`` > 1 the colour is a multisample texture and depth-stencil a multisample
renderbuffer of that many samples; reads go through a second, single-sample framebuffer
that glBlitFramebuffer resolves into (the colour averaged, depth and stencil one sample
per pixel, the implementation's choice), and :meth:`GLFramebuffer.read_samples` fetches
every colour sample with a shader (texelFetch of a sampler2DMS).

moderngl cannot attach a stencil buffer, hence raw GL. GL leaves new renderbuffers
undefined: the GL device clears them. Reads return GL's rows, bottom row first;
:class:`softpipe.gl.GLDevice` flips them.
"""

from __future__ import annotations

import ctypes
import weakref

import numpy as np

from .. import constants as gl
from ..programs.glsl import GLSLProgram
from . import calls
from .shared import SharedContext

_FETCH_SAMPLES = GLSLProgram("""#version 330 core
void main() { gl_Position = vec4(4 * (gl_VertexID & 1) - 1, 2 * (gl_VertexID & 2) - 1, 0, 1); }
""", """#version 330 core
uniform sampler2DMS samples_texture;
uniform int samples;
out vec4 frag_color;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    frag_color = texelFetch(samples_texture, ivec2(p.x / samples, p.y), p.x % samples);
}
""")
"""Pixel (x, y) of a (W S, H) target gets sample x % S of pixel (x // S, y)."""


class GLFramebuffer:
    """A ``width`` x ``height`` framebuffer object of ``samples`` samples per pixel in
    the shared context.

    ``width``, ``height``, ``hdr`` and ``samples`` are what :class:`softpipe.Context`
    reads of its framebuffer; ``fbo`` is the GL name to bind. ``release()`` deletes the
    GL objects (also done when this object is garbage collected).
    """

    def __init__(self, device: SharedContext, width: int, height: int, hdr: bool,
                 samples: int = 1):
        self.width, self.height, self.hdr, self.samples = width, height, hdr, samples
        self._device = device
        self._color_format = calls.RGBA32F if hdr else calls.RGBA8
        names: dict[str, list[int]] = {"framebuffers": [], "renderbuffers": [], "textures": []}
        with device.current() as g:
            limit = g.get_integer(calls.MAX_RENDERBUFFER_SIZE)
            if width > limit or height > limit:
                raise ValueError(f"width, height: this GL takes at most {limit} pixels, "
                                 f"got {width}x{height}")
            most = g.get_integer(calls.MAX_SAMPLES)
            if samples > most:
                raise ValueError(f"samples: this GL offers at most {most} samples per pixel, "
                                 f"got {samples}")
            self._finalizer = weakref.finalize(self, _delete, device, names)
            self._finalizer.atexit = False           # process exit frees them anyway
            self.fbo = self._framebuffer(g, names, samples, width)
            self._resolved = self._framebuffer(g, names, 1, width) if samples > 1 else self.fbo
            self._color_texture = names["textures"][0] if samples > 1 else None

    def _framebuffer(self, g, names: dict, samples: int, width: int) -> int:
        """A complete ``width`` x height framebuffer object of colour and depth-stencil
        (their names appended to ``names``), its name."""
        depth_stencil = _generate(g.glGenRenderbuffers, names["renderbuffers"])
        g.glBindRenderbuffer(calls.RENDERBUFFER, depth_stencil)
        if samples > 1:
            g.glRenderbufferStorageMultisample(calls.RENDERBUFFER, samples,
                                               calls.DEPTH32F_STENCIL8, width, self.height)
            color = _generate(g.glGenTextures, names["textures"])
            g.glBindTexture(calls.TEXTURE_2D_MULTISAMPLE, color)
            g.glTexImage2DMultisample(calls.TEXTURE_2D_MULTISAMPLE, samples, self._color_format,
                                      width, self.height, True)
            g.glBindTexture(calls.TEXTURE_2D_MULTISAMPLE, 0)
        else:
            g.glRenderbufferStorage(calls.RENDERBUFFER, calls.DEPTH32F_STENCIL8,
                                    width, self.height)
            color = _generate(g.glGenRenderbuffers, names["renderbuffers"])
            g.glBindRenderbuffer(calls.RENDERBUFFER, color)
            g.glRenderbufferStorage(calls.RENDERBUFFER, self._color_format,
                                    width, self.height)
        g.glBindRenderbuffer(calls.RENDERBUFFER, 0)
        fbo = _generate(g.glGenFramebuffers, names["framebuffers"])
        g.glBindFramebuffer(calls.FRAMEBUFFER, fbo)
        if samples > 1:
            g.glFramebufferTexture2D(calls.FRAMEBUFFER, calls.COLOR_ATTACHMENT0,
                                     calls.TEXTURE_2D_MULTISAMPLE, color, 0)
        else:
            g.glFramebufferRenderbuffer(calls.FRAMEBUFFER, calls.COLOR_ATTACHMENT0,
                                        calls.RENDERBUFFER, color)
        g.glFramebufferRenderbuffer(calls.FRAMEBUFFER, calls.DEPTH_STENCIL_ATTACHMENT,
                                    calls.RENDERBUFFER, depth_stencil)
        status = g.glCheckFramebufferStatus(calls.FRAMEBUFFER)
        if status != calls.FRAMEBUFFER_COMPLETE:
            raise RuntimeError(f"GL framebuffer incomplete: status {status:#06x}")
        g.check("GLFramebuffer")
        return fbo

    def read(self, format_: int, type_: int, dtype, channels: int) -> np.ndarray:
        """glReadPixels of the whole buffer (resolved first if multisample):
        (H, W, channels) ``dtype``, bottom row first."""
        with self._device.current() as g:
            if self.samples > 1:
                g.glBindFramebuffer(calls.READ_FRAMEBUFFER, self.fbo)
                g.glBindFramebuffer(calls.DRAW_FRAMEBUFFER, self._resolved)
                g.glDisable(gl.SCISSOR_TEST)
                bits = {calls.DEPTH_COMPONENT: gl.DEPTH_BUFFER_BIT,
                        calls.STENCIL_INDEX: gl.STENCIL_BUFFER_BIT}.get(format_,
                                                                    gl.COLOR_BUFFER_BIT)
                g.glBlitFramebuffer(0, 0, self.width, self.height, 0, 0, self.width,
                                    self.height, bits, gl.NEAREST)
                g.check("glBlitFramebuffer")
            return _read_pixels(g, self._resolved, self.width, self.height, format_, type_,
                                dtype, channels)

    def read_samples(self) -> np.ndarray:
        """Every colour sample: (H, W, S, 4), uint8 (float32 for HDR), bottom row first,
        fetched by a shader into a (W S, H) framebuffer."""
        width, samples = self.width * self.samples, self.samples
        names: dict[str, list[int]] = {"framebuffers": [], "renderbuffers": [], "textures": []}
        with self._device.current() as g:
            try:
                fbo = self._framebuffer(g, names, 1, width)      # bound: the fetch draws here
                for cap in (gl.DEPTH_TEST, gl.STENCIL_TEST, gl.BLEND, gl.SCISSOR_TEST,
                            gl.CULL_FACE):
                    g.glDisable(cap)
                g.glColorMask(True, True, True, True)
                g.glViewport(0, 0, width, self.height)
                shader = self._device.compiled(_FETCH_SAMPLES)
                # moderngl's stub: program[name] is any member; both are uniforms
                shader["samples_texture"].value = 0  # type: ignore[union-attr]
                shader["samples"].value = samples  # type: ignore[union-attr]
                g.glActiveTexture(calls.TEXTURE0)
                g.glBindTexture(calls.TEXTURE_2D_MULTISAMPLE, self._color_texture)
                vertex_array = self._device.ctx.vertex_array(shader, [])
                vertex_array.render(self._device.ctx.TRIANGLES, vertices=3)
                vertex_array.release()
                g.glBindTexture(calls.TEXTURE_2D_MULTISAMPLE, 0)
                g.check("fetching the samples")
                dtype, type_ = ((np.float32, calls.FLOAT) if self.hdr
                                else (np.uint8, calls.UNSIGNED_BYTE))
                out = _read_pixels(g, fbo, width, self.height, calls.RGBA, type_, dtype, 4)
            finally:
                _delete_names(g, names)
        return out.reshape(self.height, self.width, samples, 4)

    def release(self) -> None:
        """Delete the framebuffer objects, renderbuffers and textures now."""
        self._finalizer()


def _generate(generator, names: list) -> int:
    """One new GL name from glGen*, appended to ``names`` (to delete later)."""
    name = ctypes.c_uint(0)
    generator(1, ctypes.byref(name))
    names.append(name.value)
    return name.value


def _read_pixels(g, fbo: int, width: int, height: int, format_: int, type_: int, dtype,
                 channels: int) -> np.ndarray:
    """glReadPixels of framebuffer ``fbo``: (height, width, channels), bottom row first."""
    out = np.empty((height, width, channels), dtype=dtype)
    g.glBindFramebuffer(calls.FRAMEBUFFER, fbo)
    g.glReadBuffer(calls.COLOR_ATTACHMENT0)
    g.glBindBuffer(calls.PIXEL_PACK_BUFFER, 0)
    g.glPixelStorei(calls.PACK_ALIGNMENT, 1)
    for pname in (calls.PACK_ROW_LENGTH, calls.PACK_SKIP_ROWS, calls.PACK_SKIP_PIXELS):
        g.glPixelStorei(pname, 0)
    g.glReadPixels(0, 0, width, height, format_, type_, out.ctypes.data_as(ctypes.c_void_p))
    g.check("glReadPixels")
    return out


def _delete_names(g, names: dict) -> None:
    for kind, delete in (("framebuffers", g.glDeleteFramebuffers),
                         ("renderbuffers", g.glDeleteRenderbuffers),
                         ("textures", g.glDeleteTextures)):
        if names[kind]:
            delete(len(names[kind]), (ctypes.c_uint * len(names[kind]))(*names[kind]))


def _delete(device: SharedContext, names: dict) -> None:
    with device.current() as g:
        _delete_names(g, names)
