"""The GL device: softpipe's API drawn by a real OpenGL (Mesa llvmpipe through EGL)::

    import softpipe as sp
    from softpipe.gl import GLDevice
    ref, gl = sp.Context(256, 256), sp.Context(256, 256, device=GLDevice)
    for ctx in (ref, gl):
        ctx.enable(sp.DEPTH_TEST)
        ctx.draw(mesh)
    difference = ref.read_pixels().astype(int) - gl.read_pixels()

A Context on the :class:`GLDevice` takes every call a softpipe Context takes (it is
one; :class:`GLContext` is the shorthand ``GLContext(w, h)``); ``draw`` takes
``program=None`` (fixed function, in GLSL), a :class:`softpipe.programs.Program` with a GLSL half
(the lecture's programs carry theirs) or a bare :class:`GLSLProgram`. Needs the ``gl``
extra (moderngl) and an EGL driver; :func:`available` says whether there is one.
:mod:`softpipe.gl.lecture` gives the lecture's programs' GLSL alone (docs/glsl.md).
"""

from ..programs.glsl import GLSLProgram
from . import lecture
from .device import GLContext, GLDevice
from .shared import GLUnavailableError, available

__all__ = ["GLContext", "GLDevice", "GLSLProgram", "GLUnavailableError", "available", "lecture"]
