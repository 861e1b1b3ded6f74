"""Raw OpenGL entry points through ctypes, for the state moderngl has no API for.

moderngl wraps programs, buffers and vertex arrays but has no stencil calls and caches
some state of its own, so the twin sets every piece of fixed-function state itself,
with these functions, right before each clear or draw. Their addresses come from
``eglGetProcAddress`` (libEGL, Mesa/glvnd), which returns core GL functions too; they
act on the EGL context current on the calling thread.

The enumerants below are those softpipe's :mod:`softpipe.constants` does not define
(framebuffer objects, pixel transfer, state softpipe keeps at its default); the values
are those of the GL headers (glcorearb.h).
"""

from __future__ import annotations

import ctypes
from ctypes import CFUNCTYPE, POINTER, c_double, c_float, c_int, c_ubyte, c_uint, c_void_p
from typing import TYPE_CHECKING, Any

FRAMEBUFFER = 0x8D40
RENDERBUFFER = 0x8D41
COLOR_ATTACHMENT0 = 0x8CE0
DEPTH_STENCIL_ATTACHMENT = 0x821A
FRAMEBUFFER_COMPLETE = 0x8CD5
RGBA8 = 0x8058
RGBA32F = 0x8814
DEPTH32F_STENCIL8 = 0x8CAD
MAX_RENDERBUFFER_SIZE = 0x84E8
MAX_SAMPLES = 0x8D57
TEXTURE_2D_MULTISAMPLE = 0x9100
READ_FRAMEBUFFER = 0x8CA8
DRAW_FRAMEBUFFER = 0x8CA9

RGBA = 0x1908
DEPTH_COMPONENT = 0x1902
STENCIL_INDEX = 0x1901
UNSIGNED_BYTE = 0x1401
FLOAT = 0x1406
PACK_ALIGNMENT = 0x0D05
PACK_ROW_LENGTH = 0x0D02
PACK_SKIP_ROWS = 0x0D03
PACK_SKIP_PIXELS = 0x0D04
PIXEL_PACK_BUFFER = 0x88EB

TEXTURE_2D = 0x0DE1
TEXTURE_CUBE_MAP = 0x8513
TEXTURE_CUBE_MAP_POSITIVE_X = 0x8515
TEXTURE0 = 0x84C0
TEXTURE_MAG_FILTER = 0x2800
TEXTURE_MIN_FILTER = 0x2801
TEXTURE_WRAP_S = 0x2802
TEXTURE_WRAP_T = 0x2803
TEXTURE_WRAP_R = 0x8072
TEXTURE_MIN_LOD = 0x813A
TEXTURE_MAX_LOD = 0x813B
TEXTURE_BASE_LEVEL = 0x813C
TEXTURE_MAX_LEVEL = 0x813D
TEXTURE_LOD_BIAS = 0x8501
TEXTURE_CUBE_MAP_SEAMLESS = 0x884F
UNPACK_ROW_LENGTH = 0x0CF2
UNPACK_SKIP_ROWS = 0x0CF3
UNPACK_SKIP_PIXELS = 0x0CF4
UNPACK_ALIGNMENT = 0x0CF5
UNPACK_SKIP_IMAGES = 0x806D
UNPACK_IMAGE_HEIGHT = 0x806E
PIXEL_UNPACK_BUFFER = 0x88EC
SAMPLER_2D = 0x8B5E
SAMPLER_CUBE = 0x8B60

FUNC_ADD = 0x8006
FILL = 0x1B02
DITHER = 0x0BD0
DEPTH_CLAMP = 0x864F
RASTERIZER_DISCARD = 0x8C89
FRAMEBUFFER_SRGB = 0x8DB9
SAMPLE_ALPHA_TO_COVERAGE = 0x809E
SAMPLE_COVERAGE = 0x80A0
SAMPLE_MASK = 0x8E51
COLOR_LOGIC_OP = 0x0BF2
UNUSED_CAPABILITIES = (DITHER, DEPTH_CLAMP, RASTERIZER_DISCARD, FRAMEBUFFER_SRGB,
                       SAMPLE_ALPHA_TO_COVERAGE, SAMPLE_COVERAGE, SAMPLE_MASK, COLOR_LOGIC_OP)
"""Capabilities softpipe does not have: kept disabled for every clear and draw (GL enables
DITHER by default; softpipe never dithers)."""

_enum = _bitfield = _uint = c_uint
_boolean = c_ubyte
_sizei = c_int
_uint_p = POINTER(c_uint)

_SIGNATURES: dict[str, tuple[Any, ...]] = {
    "glEnable": (None, _enum),
    "glDisable": (None, _enum),
    "glDepthFunc": (None, _enum),
    "glDepthMask": (None, _boolean),
    "glDepthRange": (None, c_double, c_double),
    "glColorMask": (None, _boolean, _boolean, _boolean, _boolean),
    "glStencilFunc": (None, _enum, c_int, _uint),
    "glStencilOp": (None, _enum, _enum, _enum),
    "glStencilMask": (None, _uint),
    "glBlendFuncSeparate": (None, _enum, _enum, _enum, _enum),
    "glBlendEquationSeparate": (None, _enum, _enum),
    "glBlendColor": (None, c_float, c_float, c_float, c_float),
    "glCullFace": (None, _enum),
    "glFrontFace": (None, _enum),
    "glPolygonMode": (None, _enum, _enum),
    "glPolygonOffset": (None, c_float, c_float),
    "glScissor": (None, c_int, c_int, _sizei, _sizei),
    "glViewport": (None, c_int, c_int, _sizei, _sizei),
    "glClearColor": (None, c_float, c_float, c_float, c_float),
    "glClearDepth": (None, c_double),
    "glClearStencil": (None, c_int),
    "glClear": (None, _bitfield),
    "glGetError": (_enum,),
    "glGetIntegerv": (None, _enum, POINTER(c_int)),
    "glGenFramebuffers": (None, _sizei, _uint_p),
    "glDeleteFramebuffers": (None, _sizei, _uint_p),
    "glBindFramebuffer": (None, _enum, _uint),
    "glFramebufferRenderbuffer": (None, _enum, _enum, _enum, _uint),
    "glCheckFramebufferStatus": (_enum, _enum),
    "glGenRenderbuffers": (None, _sizei, _uint_p),
    "glDeleteRenderbuffers": (None, _sizei, _uint_p),
    "glBindRenderbuffer": (None, _enum, _uint),
    "glRenderbufferStorage": (None, _enum, _enum, _sizei, _sizei),
    "glRenderbufferStorageMultisample": (None, _enum, _sizei, _enum, _sizei, _sizei),
    "glTexImage2DMultisample": (None, _enum, _sizei, _enum, _sizei, _sizei, _boolean),
    "glFramebufferTexture2D": (None, _enum, _enum, _enum, _uint, c_int),
    "glBlitFramebuffer": (None, c_int, c_int, c_int, c_int, c_int, c_int, c_int, c_int,
                          _bitfield, _enum),
    "glReadBuffer": (None, _enum),
    "glReadPixels": (None, c_int, c_int, _sizei, _sizei, _enum, _enum, c_void_p),
    "glPixelStorei": (None, _enum, c_int),
    "glBindBuffer": (None, _enum, _uint),
    "glFinish": (None,),
    "glGenTextures": (None, _sizei, _uint_p),
    "glDeleteTextures": (None, _sizei, _uint_p),
    "glActiveTexture": (None, _enum),
    "glBindTexture": (None, _enum, _uint),
    "glBindSampler": (None, _uint, _uint),
    "glTexImage2D": (None, _enum, c_int, c_int, _sizei, _sizei, c_int, _enum, _enum, c_void_p),
    "glTexParameteri": (None, _enum, _enum, c_int),
    "glTexParameterf": (None, _enum, _enum, c_float),
}


EGL_DRAW = 0x3059
EGL_READ = 0x305A


class EGL:
    """The libEGL calls the twin needs: function addresses and the current context."""

    def __init__(self, library: str = "libEGL.so.1"):
        egl = ctypes.CDLL(library)
        self.get_proc_address = egl.eglGetProcAddress
        self.get_proc_address.restype = c_void_p
        self.get_proc_address.argtypes = [ctypes.c_char_p]
        for name in ("eglGetCurrentDisplay", "eglGetCurrentContext"):
            getattr(egl, name).restype = c_void_p
        egl.eglGetCurrentSurface.restype = c_void_p
        egl.eglGetCurrentSurface.argtypes = [c_int]
        egl.eglMakeCurrent.restype = c_uint
        egl.eglMakeCurrent.argtypes = [c_void_p] * 4
        self._egl = egl

    def current(self) -> tuple:
        """(display, draw surface, read surface, context) current on this thread."""
        egl = self._egl
        return (egl.eglGetCurrentDisplay(), egl.eglGetCurrentSurface(EGL_DRAW),
                egl.eglGetCurrentSurface(EGL_READ), egl.eglGetCurrentContext())

    def make_current(self, display, draw, read, context) -> None:
        """eglMakeCurrent; OSError if it fails (e.g. the context is current elsewhere)."""
        if not self._egl.eglMakeCurrent(display, draw, read, context):
            raise OSError("eglMakeCurrent failed (is the GL context current on another "
                          "thread?)")


class GLFunctions:
    """The GL functions of :data:`_SIGNATURES` as attributes (``gl.glEnable(cap)``)."""

    def __init__(self, egl: EGL):
        for name, (restype, *argtypes) in _SIGNATURES.items():
            address = egl.get_proc_address(name.encode())
            if not address:
                raise OSError(f"eglGetProcAddress found no {name}")
            setattr(self, name, CFUNCTYPE(restype, *argtypes)(address))

    if TYPE_CHECKING:
        def __getattr__(self, name: str) -> Any:
            """The functions set above, by name, for type checkers (not defined at run time)."""

    def errors(self) -> list[int]:
        """The GL error codes recorded since the last call (glGetError until NO_ERROR)."""
        codes: list[int] = []
        while (code := self.glGetError()) != 0 and len(codes) < 8:
            codes.append(code)
        return codes

    def check(self, where: str) -> None:
        """Raise RuntimeError if GL recorded an error since the last check."""
        codes = self.errors()
        if codes:
            raise RuntimeError(f"{where}: OpenGL error {', '.join(f'{c:#06x}' for c in codes)}")

    def get_integer(self, pname: int) -> int:
        """glGetIntegerv for a single-valued parameter."""
        value = c_int(0)
        self.glGetIntegerv(pname, ctypes.byref(value))
        return value.value
