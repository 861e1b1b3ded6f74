"""The one OpenGL context of the process: a standalone moderngl context on EGL.

Creating a context costs about 0.1 s and every GL device only needs its own framebuffer
object, so all of them share this one (made on first use). It is a 3.3+ core context;
without a GPU driver it is Mesa's llvmpipe. Each clear, draw or read of a GL
device makes it current on the calling thread and afterwards makes current again what
was current before (another library's EGL context, or none): between calls no thread
holds it, so any thread may use the GL devices, one call at a time (an EGL context is
current on at most one thread).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..programs.glsl import GLSLProgram
from .calls import EGL, GLFunctions

if TYPE_CHECKING:
    import moderngl


class GLUnavailableError(RuntimeError):
    """No OpenGL context could be made (no moderngl, no libEGL, no EGL device)."""


@dataclass
class SharedContext:
    """The shared moderngl context, the raw GL functions and the compiled programs."""

    ctx: moderngl.Context
    egl: EGL
    egl_context: tuple
    """(display, no surface, no surface, context) of ``ctx``, for eglMakeCurrent."""
    gl: GLFunctions
    programs: dict[GLSLProgram, moderngl.Program] = field(default_factory=dict)
    """The moderngl Programs compiled so far."""

    @contextmanager
    def current(self) -> Iterator[GLFunctions]:
        """Make the shared context current on this thread for a block, then make current
        again whatever was (another library's context, or none)."""
        before = self.egl.current()
        switch = before[3] != self.egl_context[3]
        if switch:
            self.egl.make_current(*self.egl_context)
        try:
            yield self.gl
        finally:
            if switch:
                self._restore(before)

    def _restore(self, before: tuple) -> None:
        """Make ``before`` current, or no context where it is none or was destroyed."""
        release = (self.egl_context[0], None, None, None)
        try:
            self.egl.make_current(*(before if before[3] else release))
        except OSError:
            self.egl.make_current(*release)

    def compiled(self, program: GLSLProgram) -> moderngl.Program:
        """The moderngl Program of ``program``, compiled once per process."""
        if program not in self.programs:
            self.programs[program] = self.ctx.program(vertex_shader=program.vertex_source,
                                                      fragment_shader=program.fragment_source)
        return self.programs[program]


_shared: SharedContext | None = None
_failure: str | None = None


def shared_context() -> SharedContext:
    """The shared context, made on the first call; GLUnavailableError if none can be."""
    global _shared, _failure
    if _shared is not None:
        return _shared
    if _failure is None:
        try:
            import moderngl
            egl = EGL()
            before = egl.current()
            # moderngl's stub types **settings as dicts; backend is a str
            ctx = moderngl.create_standalone_context(backend="egl",  # type: ignore[arg-type]
                                                     require=330)
            # moderngl made the new context current: note it, then restore the caller's
            _shared = SharedContext(ctx, egl, egl.current(), GLFunctions(egl))
            _shared._restore(before)
            return _shared
        except ImportError as error:
            _failure = f"the GL twin needs moderngl (pip install softpipe[gl]): {error}"
        except Exception as error:  # moderngl raises a plain Exception when EGL fails
            _failure = (f"no OpenGL 3.3 context through EGL "
                        f"(moderngl.create_standalone_context(backend='egl')): {error}")
    raise GLUnavailableError(_failure)


def available() -> bool:
    """True if an OpenGL context can be made here (it is made and kept if so)."""
    try:
        shared_context()
    except GLUnavailableError:
        return False
    return True
