"""The GL twin: softpipe's API drawn by a real OpenGL (Mesa llvmpipe through EGL).

    import softpipe as sp
    from softpipe.gl import GLContext
    ref, gl = sp.Context(256, 256), GLContext(256, 256)
    for ctx in (ref, gl):
        ctx.enable(sp.DEPTH_TEST)
        ctx.draw(mesh)
    difference = ref.read_pixels().astype(int) - gl.read_pixels()

:class:`GLContext` has the methods of :class:`softpipe.Context` (it is one); ``draw``
takes ``program=None`` (fixed function, in GLSL) or a :class:`GLSLProgram`. Needs the
``gl`` extra (moderngl) and an EGL driver; :func:`available` says whether there is one.
:mod:`softpipe.gl.lecture` has the lecture's Cg programs in GLSL (docs/glsl.md).
"""

from . import lecture
from .context import GLContext
from .device import GLUnavailableError, available
from .program import GLSLProgram

__all__ = ["GLContext", "GLSLProgram", "GLUnavailableError", "available", "lecture"]
