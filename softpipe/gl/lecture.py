"""The GLSL halves of the lecture's programs under the factories' names, for code that
wants the shaders alone (to read them, or to check your own GLSL against: docs/glsl.md).

Each factory has the signature of its twin in :mod:`softpipe.programs` and returns that
program's ``glsl``: the variant is chosen and validated once, by the one factory. A
:class:`~softpipe.programs.Program` drawn on a GL device uses the same shaders; this
module is only the shortcut to them.

=============================  ==========================  =========================================
Cg example                     factory                     variants
=============================  ==========================  =========================================
C7E1v/C7E2f_reflection         :func:`reflection_program`  environment, per_fragment, vertex_indices
C7E3v/C7E4f_refraction         :func:`refraction_program`  formula
C7E5v/C7E6f_dispersion         :func:`dispersion_program`  fresnel, per_fragment
C8E1v_bumpWall/C8E2f_bumpSurf  :func:`bump_program`        normalize, specular
(a textured surface)           :data:`DECAL`
=============================  ==========================  =========================================
"""

from __future__ import annotations

from .. import programs
from ..programs.glsl import CG_LIBRARY, GLSLProgram, glsl, shaders


def _glsl(program: programs.Program) -> GLSLProgram:
    """The GLSL half of a lecture program (each has one)."""
    assert program.glsl is not None
    return program.glsl


def reflection_program(environment: str = "cube", per_fragment: bool = False,
                       vertex_indices: bool = False) -> GLSLProgram:
    """The GLSL of :func:`softpipe.programs.reflection_program` (same variants)."""
    return _glsl(programs.reflection_program(environment, per_fragment, vertex_indices))


def refraction_program(formula: str = "cg") -> GLSLProgram:
    """The GLSL of :func:`softpipe.programs.refraction_program` (same variants)."""
    return _glsl(programs.refraction_program(formula))


def dispersion_program(fresnel: str = "empirical", per_fragment: bool = False) -> GLSLProgram:
    """The GLSL of :func:`softpipe.programs.dispersion_program` (same variants)."""
    return _glsl(programs.dispersion_program(fresnel, per_fragment))


def bump_program(normalize: str = "cube", specular: bool = False) -> GLSLProgram:
    """The GLSL of :func:`softpipe.programs.bump_program` (same variants)."""
    return _glsl(programs.bump_program(normalize, specular))


DECAL = _glsl(programs.DECAL)
"""The GLSL of :data:`softpipe.programs.DECAL`: ``texture(decalMap, texCoord)``, unlit."""

__all__ = ["CG_LIBRARY", "DECAL", "bump_program", "dispersion_program", "glsl",
           "reflection_program", "refraction_program", "shaders"]
