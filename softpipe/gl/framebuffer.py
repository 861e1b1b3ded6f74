"""The twin's framebuffer: a framebuffer object of two renderbuffers, made with raw GL.

- colour: GL_RGBA8, or GL_RGBA32F with ``hdr=True`` (softpipe's uint8 / float32 buffer);
- depth and stencil: one GL_DEPTH32F_STENCIL8 renderbuffer, a float32 depth buffer like
  softpipe's (GL_DEPTH_COMPONENT32F) and 8 stencil bits.

moderngl cannot attach a stencil buffer, hence raw GL. GL leaves new renderbuffers
undefined: the GL device clears them. Reads return GL's rows, bottom row first;
:class:`softpipe.gl.GLDevice` flips them.
"""

from __future__ import annotations

import ctypes
import weakref

import numpy as np

from . import calls
from .shared import SharedContext


class GLFramebuffer:
    """A ``width`` x ``height`` framebuffer object in the shared context.

    ``width``, ``height`` and ``hdr`` are what :class:`softpipe.Context` reads of its
    framebuffer; ``fbo`` is the GL name to bind. ``release()`` deletes the GL objects
    (also done when this object is garbage collected).
    """

    def __init__(self, device: SharedContext, width: int, height: int, hdr: bool):
        self.width, self.height, self.hdr = width, height, hdr
        self._device = device
        with device.current() as g:
            limit = g.get_integer(calls.MAX_RENDERBUFFER_SIZE)
            if width > limit or height > limit:
                raise ValueError(f"width, height: this GL takes at most {limit} pixels, "
                                 f"got {width}x{height}")
            renderbuffers = (ctypes.c_uint * 2)()
            g.glGenRenderbuffers(2, renderbuffers)
            formats = (calls.RGBA32F if hdr else calls.RGBA8, calls.DEPTH32F_STENCIL8)
            for name, format_ in zip(renderbuffers, formats, strict=True):
                g.glBindRenderbuffer(calls.RENDERBUFFER, name)
                g.glRenderbufferStorage(calls.RENDERBUFFER, format_, width, height)
            g.glBindRenderbuffer(calls.RENDERBUFFER, 0)
            fbo = ctypes.c_uint(0)
            g.glGenFramebuffers(1, ctypes.byref(fbo))
            self.fbo = fbo.value
            self._finalizer = weakref.finalize(self, _delete, device, self.fbo, renderbuffers)
            self._finalizer.atexit = False           # process exit frees them anyway
            g.glBindFramebuffer(calls.FRAMEBUFFER, self.fbo)
            g.glFramebufferRenderbuffer(calls.FRAMEBUFFER, calls.COLOR_ATTACHMENT0,
                                        calls.RENDERBUFFER, renderbuffers[0])
            g.glFramebufferRenderbuffer(calls.FRAMEBUFFER, calls.DEPTH_STENCIL_ATTACHMENT,
                                        calls.RENDERBUFFER, renderbuffers[1])
            status = g.glCheckFramebufferStatus(calls.FRAMEBUFFER)
            if status != calls.FRAMEBUFFER_COMPLETE:
                raise RuntimeError(f"GL framebuffer incomplete: status {status:#06x}")
            g.check("GLFramebuffer")

    def read(self, format_: int, type_: int, dtype, channels: int) -> np.ndarray:
        """glReadPixels of the whole buffer: (H, W, channels) ``dtype``, bottom row first."""
        out = np.empty((self.height, self.width, channels), dtype=dtype)
        with self._device.current() as g:
            g.glBindFramebuffer(calls.FRAMEBUFFER, self.fbo)
            g.glReadBuffer(calls.COLOR_ATTACHMENT0)
            g.glBindBuffer(calls.PIXEL_PACK_BUFFER, 0)
            g.glPixelStorei(calls.PACK_ALIGNMENT, 1)
            for pname in (calls.PACK_ROW_LENGTH, calls.PACK_SKIP_ROWS, calls.PACK_SKIP_PIXELS):
                g.glPixelStorei(pname, 0)
            g.glReadPixels(0, 0, self.width, self.height, format_, type_,
                           out.ctypes.data_as(ctypes.c_void_p))
            g.check("glReadPixels")
        return out

    def release(self) -> None:
        """Delete the framebuffer object and its renderbuffers now."""
        self._finalizer()


def _delete(device: SharedContext, fbo: int, renderbuffers) -> None:
    with device.current() as g:
        g.glDeleteFramebuffers(1, ctypes.byref(ctypes.c_uint(fbo)))
        g.glDeleteRenderbuffers(2, renderbuffers)
