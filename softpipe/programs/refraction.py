"""Refraction, the lecture's section 3b and Cg examples C7E3v/C7E4f::

    C7E3v_refraction:  I = normalize(positionW - eyePositionW);  T = refract(I, N, etaRatio)
    C7E4f_refraction:  color = lerp(tex2D(decalMap, texCoord), texCUBE(environmentMap, T),
                                    transmittance)

Only the first interface is modelled (the ray enters the object and looks up the
environment), as in Cg. :func:`~softpipe.programs.refraction_program` picks the formula for T:

- "cg": Cg's ``refract``, ``T * (cosT2 > 0)`` (:func:`softpipe.cg.refract`);
- "slide": the slide's ``t = r i + (w - k) n``, ``w = -(i.n) r``,
  ``k = sqrt(1 + (w - r)(w + r))`` (:func:`~softpipe.cg.refract_slide`), the
  same vector by algebra;
- "small_angle": ``t = normalize(-c n + i)`` with the uniform ``smallAngleC`` (c about 1
  for water), cheap and right only near normal incidence.

Under total internal reflection "cg" and "slide" give T = 0 and the cube-map lookup of
the zero vector is undefined in GL; softpipe's lookup returns the +Z face's centre
(docs/stability.md). Uniforms: ``modelToWorld``, ``eyePositionW``, ``etaRatio`` (> 0),
``transmittance``; textures ``decalMap``, ``environmentMap`` (a CubeMap).
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import partial

import numpy as np

from ..cg import normalize, per_vertex, refract, refract_slide, refract_small_angle
from ..textures.sampling import texture_cube
from . import uniforms as read
from .glsl import CG_LIBRARY, DECAL_LERP, ENVIRONMENT, WORLD_VERTEX, shaders
from .program import Program, VertexOutput, fragment_program
from .reflection import decal_lerp
from .world_space import world_vertices

FORMULAS = {"cg": refract, "slide": refract_slide, "small_angle": refract_small_angle}


@fragment_program(varyings={"texCoord": 2, "T": 3}, uniforms={"transmittance": ()},
                  textures=("decalMap", "environmentMap"), derivatives=("texCoord",))
def C7E4f_refraction(texCoord, T, texCoord_dx, texCoord_dy, transmittance, decalMap,
                     environmentMap):
    """C7E4f_refraction: lerp(decal, texCUBE(environmentMap, T), transmittance)."""
    refracted = texture_cube(environmentMap, T[0], T[1], T[2])
    return decal_lerp(decalMap, texCoord, texCoord_dx, texCoord_dy, refracted, transmittance)


def C7E3v_refraction(attributes: Mapping[str, np.ndarray], uniforms: Mapping[str, object],
                     formula: str = "cg") -> VertexOutput:
    """C7E3v_refraction: oPosition, oTexCoord and T of the normalized I per vertex.

    Parameters
    ----------
    attributes : mapping of str to ndarray
        ``"position"`` (N, 4) float64; ``"normal"`` (N, 3) and ``"texcoord"`` (N, 2)
        where the mesh has them (else (0, 0, 1) and (0, 0)).
    uniforms : mapping of str to object
        ``modelViewProj`` (4, 4) (built in), ``modelToWorld`` (4, 4), ``eyePositionW``
        (3,), ``transmittance``, and ``etaRatio`` (> 0) or, for "small_angle",
        ``smallAngleC``.
    formula : "cg", "slide" or "small_angle"
        T's formula (module docstring); :func:`~softpipe.programs.refraction_program` binds it.

    Returns
    -------
    VertexOutput
        Clip positions (N, 4) float64; varyings ``texCoord`` (N, 2) and ``T`` (N, 3).
    """
    read.scalar(uniforms, "transmittance")
    if formula == "small_angle":
        ratio = read.scalar(uniforms, "smallAngleC")
    else:
        ratio = read.scalar(uniforms, "etaRatio", minimum=0.0, strict=True)
    world = world_vertices(attributes, uniforms)
    incident = per_vertex(normalize, world.incident)
    t = per_vertex(FORMULAS[formula], incident, world.normal, ratio)
    return VertexOutput(world.clip, {"texCoord": world.texcoord, "T": t})


# -- the GLSL twin (softpipe.programs.glsl) ----------------------------------

_GLSL_VERTEX = """
#if defined(SMALL_ANGLE)
uniform float smallAngleC;
#define REFRACT(i, n) smallAngleRefract(i, n, smallAngleC)
#elif defined(SLIDE)
uniform float etaRatio;
#define REFRACT(i, n) slideRefract(i, n, etaRatio)
#else
uniform float etaRatio;
#define REFRACT(i, n) cgRefract(i, n, etaRatio)
#endif
void main() {                                         // C7E3v_refraction
    vec3 n, incident;
    worldSpace(n, incident);
    texCoord = texcoord;
    T = REFRACT(normalize(incident), n);
}
"""

_GLSL_VARYINGS = """
VARYING vec2 texCoord;
VARYING vec3 T;
"""

_GLSL_FRAGMENT = """
uniform float transmittance;
void main() {                                         // C7E4f_refraction
    fragColor = decalLerp(environment(T), transmittance);
}
"""


def refraction_program(formula: str = "cg") -> Program:
    """C7E3v/C7E4f with T by ``formula``: "cg", "slide" or "small_angle" (module
    docstring)."""
    if formula not in FORMULAS:
        raise ValueError(f"formula: expected one of {tuple(FORMULAS)}, got {formula!r}")
    defines = {"cg": (), "slide": ("SLIDE",), "small_angle": ("SMALL_ANGLE",)}[formula]
    return Program(partial(C7E3v_refraction, formula=formula), C7E4f_refraction,
                   glsl=shaders((*defines, "ENV_CUBE"), _GLSL_VARYINGS,
                                (CG_LIBRARY, WORLD_VERTEX, _GLSL_VERTEX),
                                (CG_LIBRARY, ENVIRONMENT, DECAL_LERP, _GLSL_FRAGMENT)))
