"""Programs: what the vertex and fragment stages run, in the shape of Cg's entry points.

A **vertex program** is a plain Python callable working on all vertices at once (NumPy):

    program(attributes, uniforms) -> VertexOutput(position, varyings)

``attributes`` maps attribute names ("position" (N, 4), "normal" (N, 3), "texcoord" (N, 2),
"color" (N, 4), where the mesh has them) to float64 arrays; ``uniforms`` maps names to
values and always holds the GL state's matrices (see :mod:`softpipe.context`).

A **fragment program** is a Numba function of one fragment, declared with
:func:`fragment_program`: its parameters are, in order, the varyings it reads (small
float64 tuples), its uniforms and its textures (arrays), and it returns (r, g, b, a).
The fragment loop is generated around it and compiled with it (module
:mod:`softpipe.pipeline.raster`), so the call costs nothing and only the varyings it
declares are interpolated.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .dependencies import dependency_hash
from .glsl import GLSLProgram

MAX_VARYING_COMPONENTS = 64
"""Most float components a fragment program's varyings may hold in all: GL 4.6's minimum
of GL_MAX_VERTEX_OUTPUT_COMPONENTS. The loop interpolates each component in its own
unrolled lines, so compile time grows with them (16 varyings of 16 took 113 s)."""


@dataclass(frozen=True)
class VertexOutput:
    """What a vertex program returns.

    Parameters
    ----------
    position : (N, 4) float array
        Clip-space positions, one per vertex.
    varyings : mapping of str to (N, k) or (N,) float arrays
        Per-vertex values to interpolate, by name; only those the fragment program
        declares are read, and each must have the declared k (1..16) columns.
    """

    position: np.ndarray
    varyings: Mapping[str, np.ndarray] = field(default_factory=dict)


class FragmentProgram:
    """A per-fragment function plus the declaration the fragment loop is generated from.

    Attributes
    ----------
    kernel : numba dispatcher of the function.
    varyings : dict name -> number of float components, in parameter order.
    uniforms, textures : tuples of names, in parameter order.
    uniform_shapes : dict name -> the shape ``draw`` requires (``()`` a scalar), or None
        where the program declared only the name (any finite scalar or array).
    checked : its loop is compiled with bounds checks and catches the program's
        exceptions (docs/reliability.md); by default True for a program defined outside
        softpipe.
    """

    def __init__(self, function: Callable, varyings: Mapping[str, int],
                 uniforms: tuple[str, ...] | Mapping[str, tuple[int, ...]],
                 textures: tuple[str, ...], derivatives: tuple[str, ...] = (),
                 checked: bool | None = None):
        shapes = (dict(uniforms) if isinstance(uniforms, Mapping)
                  else dict.fromkeys(uniforms))
        for name, shape in shapes.items():
            if shape is not None and not (isinstance(shape, tuple) and all(
                    isinstance(n, int) and n >= 1 for n in shape)):
                raise ValueError(f"uniforms[{name!r}]: shape must be a tuple of sizes >= 1 "
                                 f"(() for a scalar), got {shape!r}")
        uniforms = tuple(shapes)
        for name, size in varyings.items():
            if not isinstance(size, int) or not 1 <= size <= 16:
                raise ValueError(f"varyings[{name!r}]: size must be an int in 1..16, got {size!r}")
        total = sum(varyings.values())
        if total > MAX_VARYING_COMPONENTS:
            raise ValueError(f"varyings: {total} components in all, more than "
                             f"MAX_VARYING_COMPONENTS = {MAX_VARYING_COMPONENTS}")
        unknown = [name for name in derivatives if name not in varyings]
        if unknown:
            raise ValueError(f"derivatives: {unknown} are not declared varyings")
        slopes = [f"{name}_{axis}" for name in derivatives for axis in ("dx", "dy")]
        expected = [*varyings, *slopes, *uniforms, *textures]
        params = list(inspect.signature(function).parameters)
        if params != expected:
            raise ValueError(
                f"fragment_program {function.__name__}: parameters {params} must be the "
                f"varyings, their derivatives, uniforms and textures in declaration "
                f"order: {expected}")
        self.derivatives = tuple(derivatives)
        self.function = function
        self.name = function.__name__
        self.module = function.__module__
        # Not cached on its own: the program is compiled into each generated loop, whose
        # disk cache is keyed on the program's dependencies and softpipe's (Numba's own cache
        # would keep a program compiled against old versions of the samplers it calls).
        # forceinline: LLVM merges it into each loop (docs/programs.md, "inlined by LLVM").
        # A user's program is compiled with bounds checks: an index past a uniform array
        # raises IndexError (reported as FragmentProgramError) instead of reading or
        # writing outside it. softpipe's own programs read only the shapes they declare.
        if checked is not None and not isinstance(checked, bool):
            raise TypeError(f"checked: expected True, False or None, got {checked!r}")
        self.checked = (not (self.module == "softpipe" or self.module.startswith("softpipe."))
                        if checked is None else checked)
        self.kernel = njit(function, error_model="numpy", forceinline=True,
                           boundscheck=True if self.checked else None)
        self.varyings = dict(varyings)
        self.uniforms = uniforms
        self.uniform_shapes = shapes
        self.textures = tuple(textures)
        self.__doc__ = function.__doc__

    def dependency_hash(self) -> str:
        """Changes when the program's code, or a global, helper or constant it reads,
        changes (``softpipe.programs.dependencies.dependency_hash``); taken at each
        draw, it keys the compiled loops."""
        return dependency_hash(self.function)

    @property
    def importable(self) -> bool:
        """True when a generated module can import this program by module and name
        (needed for the on-disk compile cache; notebook programs are compiled in memory)."""
        module = inspect.getmodule(self.function)
        return (self.module != "__main__" and getattr(module, "__file__", None) is not None
                and getattr(module, self.name, None) is self)

    def __repr__(self) -> str:
        return f"<fragment program {self.module}.{self.name} varyings={self.varyings}>"


def fragment_program(varyings: Mapping[str, int] | None = None,
                     uniforms: tuple[str, ...] | Mapping[str, tuple[int, ...]] = (),
                     textures: tuple[str, ...] = (), derivatives: tuple[str, ...] = (),
                     checked: bool | None = None):
    """Declare a fragment program, the way a Cg fragment entry point lists its inputs.

    >>> @fragment_program(varyings={"color": 4})
    ... def vertex_color(color):
    ...     return color[0], color[1], color[2], color[3]

    For each varying named in ``derivatives`` the program also receives its screen-space
    derivatives (GLSL's dFdx, dFdy), as two tuples ``NAME_dx, NAME_dy`` after the
    varyings: exact, from the triangle's plane equations (see
    :mod:`softpipe.pipeline.raster`), for choosing mip levels.

    ``uniforms`` is a tuple of names, or a mapping of names to the shapes the program
    indexes (``{"etaRatio": (3,), "fresnelPower": ()}``): ``draw`` then refuses any other
    shape before the loop runs, since compiled code reads ``etaRatio[2]`` unchecked.

    Parameters
    ----------
    varyings : mapping of str to int, optional
        Varying name -> number of float64 components (1..16, at most
        :data:`~softpipe.programs.program.MAX_VARYING_COMPONENTS` in all); each arrives as a tuple.
    uniforms : tuple of str, or mapping of str to tuple of int
        Uniform names, or names -> required shapes (``()`` a scalar).
    textures : tuple of str
        Texture names; each arrives as its texture's sampler tuple.
    derivatives : tuple of str
        Varyings whose ``NAME_dx``, ``NAME_dy`` (tuples of the same length) the program
        also receives.
    checked : bool, optional
        Bounds checks on and exceptions caught, each reported as
        :class:`~softpipe.errors.FragmentProgramError` with the draw undone. The default,
        None, checks every program defined outside softpipe; ``checked=False`` is your
        promise that the program reads only within its arrays, for speed (an index out
        of range then reads or writes outside the array, and may crash the process).

    Returns
    -------
    callable
        A decorator: the function (parameters in the order varyings, derivatives,
        uniforms, textures; returning (r, g, b, a)) -> :class:`FragmentProgram`.
    """
    def wrap(function: Callable) -> FragmentProgram:
        declared = uniforms if isinstance(uniforms, Mapping) else tuple(uniforms)
        return FragmentProgram(function, varyings or {}, declared, tuple(textures),
                               tuple(derivatives), checked)
    return wrap


@dataclass(frozen=True)
class Program:
    """A vertex program and a fragment program, drawn together by ``Context.draw``, and
    optionally the same pair in GLSL for the GL device.

    Parameters
    ----------
    vertex : callable(attributes, uniforms) -> VertexOutput
        The NumPy vertex program: ``attributes`` maps names to (N, k) float64 arrays
        (module docstring), and it returns clip positions (N, 4) and varyings (N, k).
    fragment : FragmentProgram
        The Numba fragment program (:func:`fragment_program`).
    glsl : GLSLProgram or None
        The GLSL twin (:class:`~softpipe.programs.glsl.GLSLProgram`) that
        :class:`softpipe.gl.GLDevice` draws, or None for a program softpipe alone runs.
        The lecture's programs carry theirs, written beside their Numba code.
    """

    vertex: Callable[[Mapping[str, np.ndarray], Mapping[str, object]], VertexOutput]
    fragment: FragmentProgram
    glsl: GLSLProgram | None = None

    def __post_init__(self):
        if not callable(self.vertex):
            raise TypeError("vertex: expected a callable vertex program")
        if not isinstance(self.fragment, FragmentProgram):
            raise TypeError("fragment: expected a function declared with @fragment_program")
        if self.glsl is not None and not isinstance(self.glsl, GLSLProgram):
            raise TypeError(f"glsl: expected a softpipe.programs.glsl.GLSLProgram or None, "
                            f"got {type(self.glsl).__name__}")
