"""The Fresnel effect and chromatic dispersion, the lecture's section 3c and Cg examples
C7E5v/C7E6f::

    C7E5v_dispersion:  R = reflect(I, N);  I = normalize(I);
                       TRed, TGreen, TBlue = refract(I, N, etaRatio.x / .y / .z);
                       reflectionFactor = fresnelBias + fresnelScale * pow(1 + dot(I, N),
                                                                          fresnelPower)
    C7E6f_dispersion:  reflectedColor = texCUBE(environmentMap, R);
                       refractedColor = (texCUBE(environmentMap, TRed).r,
                                         texCUBE(environmentMap, TGreen).g,
                                         texCUBE(environmentMap, TBlue).b, 1);
                       color = lerp(refractedColor, reflectedColor, reflectionFactor)

Cg binds the same cube map to four samplers (environmentMap0..3, a profile limit); here
one texture ``environmentMap`` serves the four lookups.
:func:`~softpipe.programs.dispersion_program` picks the Fresnel factor: "empirical" (Cg's,
unclamped, interpolated as it is), "clamped" (the slide's max(0, min(1, ...))) or
"exact" (the Fresnel equations for unpolarized light with etaRatio.y, the reference);
and with ``per_fragment`` the whole computation runs per
fragment from the interpolated I and N (empirical factor, unclamped as Cg's).

Physically ordered ratios n_air / n_glass have red's largest (blue bends more: normal
dispersion), e.g. (1/1.51, 1/1.52, 1/1.53); the slide says the opposite. Uniforms:
``modelToWorld``, ``eyePositionW``, ``etaRatio`` (3,) > 0, ``fresnelBias``,
``fresnelScale``, ``fresnelPower`` >= 0; texture ``environmentMap`` (a CubeMap).
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import partial

import numpy as np
from numba import njit

from ..cg import fresnel_empirical, fresnel_exact, lerp, normalize, per_vertex, reflect, refract
from ..textures.sampling import texture_cube
from . import uniforms as read
from .glsl import CG_LIBRARY, ENVIRONMENT, WORLD_VERTEX, shaders
from .program import Program, VertexOutput, fragment_program
from .world_space import world_vertices

FRESNEL = ("empirical", "clamped", "exact")


@njit(cache=True, inline="always", error_model="numpy")
def dispersed_color(environment, r, t_red, t_green, t_blue, reflection_factor):
    """C7E6f's body: lerp(refracted (one lookup per channel), reflected, factor)."""
    reflected = texture_cube(environment, r[0], r[1], r[2])
    red = texture_cube(environment, t_red[0], t_red[1], t_red[2])[0]
    green = texture_cube(environment, t_green[0], t_green[1], t_green[2])[1]
    blue = texture_cube(environment, t_blue[0], t_blue[1], t_blue[2])[2]
    return lerp((red, green, blue, 1.0), reflected, reflection_factor)


@fragment_program(varyings={"R": 3, "TRed": 3, "TGreen": 3, "TBlue": 3,
                            "reflectionFactor": 1}, textures=("environmentMap",))
def C7E6f_dispersion(R, TRed, TGreen, TBlue, reflectionFactor, environmentMap):
    """C7E6f_dispersion: lerp(refractedColor, reflectedColor, reflectionFactor)."""
    return dispersed_color(environmentMap, R, TRed, TGreen, TBlue, reflectionFactor[0])


@fragment_program(varyings={"I": 3, "N": 3},
                  uniforms={"etaRatio": (3,), "fresnelBias": (), "fresnelScale": (),
                            "fresnelPower": ()},
                  textures=("environmentMap",))
def dispersion_per_fragment(I, N, etaRatio, fresnelBias, fresnelScale, fresnelPower,
                            environmentMap):
    """C7E5v's vectors and factor per fragment (N renormalized), then C7E6f."""
    n = normalize(N)
    r = reflect(I, n)
    i = normalize(I)
    factor = fresnel_empirical(i, n, fresnelBias, fresnelScale, fresnelPower, False)
    return dispersed_color(environmentMap, r, refract(i, n, etaRatio[0]),
                           refract(i, n, etaRatio[1]), refract(i, n, etaRatio[2]), factor)


@njit(cache=True, error_model="numpy")
def _fresnel_rows(i, n, fresnel, eta, bias, scale, power):
    out = np.empty(i.shape[0])
    for row in range(i.shape[0]):
        a = (i[row, 0], i[row, 1], i[row, 2])
        b = (n[row, 0], n[row, 1], n[row, 2])
        if fresnel == 2:
            out[row] = fresnel_exact(a, b, eta)
        else:
            out[row] = fresnel_empirical(a, b, bias, scale, power, fresnel == 1)
    return out


def C7E5v_dispersion(attributes: Mapping[str, np.ndarray], uniforms: Mapping[str, object],
                     fresnel: str = "empirical", per_fragment: bool = False) -> VertexOutput:
    """C7E5v_dispersion: R, the three T and the reflection factor per vertex; with
    ``per_fragment`` I and N for the fragment program.

    Parameters
    ----------
    attributes : mapping of str to ndarray
        ``"position"`` (N, 4) float64; ``"normal"`` (N, 3) where the mesh has it (else
        (0, 0, 1)).
    uniforms : mapping of str to object
        ``modelViewProj`` (4, 4) (built in), ``modelToWorld`` (4, 4), ``eyePositionW``
        (3,), ``etaRatio`` (3,) > 0, ``fresnelBias``, ``fresnelScale``,
        ``fresnelPower`` >= 0.
    fresnel, per_fragment
        The variant (module docstring); :func:`~softpipe.programs.dispersion_program` binds them.

    Returns
    -------
    VertexOutput
        Clip positions (N, 4) float64; varyings ``R``, ``TRed``, ``TGreen``, ``TBlue``
        (N, 3) and ``reflectionFactor`` (N,), or with ``per_fragment`` ``I`` and ``N``
        (N, 3).
    """
    eta = read.array(uniforms, "etaRatio", (3,), positive=True)
    bias = read.scalar(uniforms, "fresnelBias")
    scale = read.scalar(uniforms, "fresnelScale")
    power = read.scalar(uniforms, "fresnelPower", minimum=0.0)
    world = world_vertices(attributes, uniforms)
    if per_fragment:
        return VertexOutput(world.clip, {"I": world.incident, "N": world.normal})
    r = per_vertex(reflect, world.incident, world.normal)
    i = per_vertex(normalize, world.incident)
    factor = _fresnel_rows(i, world.normal, FRESNEL.index(fresnel), eta[1], bias, scale, power)
    varyings = {"R": r, "reflectionFactor": factor}
    for name, ratio in zip(("TRed", "TGreen", "TBlue"), eta, strict=True):
        varyings[name] = per_vertex(refract, i, world.normal, ratio)
    return VertexOutput(world.clip, varyings)


# -- the GLSL twin (softpipe.programs.glsl) ----------------------------------

_FRESNEL_GLSL = """
uniform vec3 etaRatio;
uniform float fresnelBias;
uniform float fresnelScale;
uniform float fresnelPower;
float reflectionCoefficient(vec3 i, vec3 n) {
#if defined(FRESNEL_EXACT)
    return fresnelExact(i, n, etaRatio.y);
#elif defined(FRESNEL_CLAMPED)
    return clamp(fresnelEmpirical(i, n, fresnelBias, fresnelScale, fresnelPower), 0.0, 1.0);
#else
    return fresnelEmpirical(i, n, fresnelBias, fresnelScale, fresnelPower);
#endif
}
"""

_GLSL_VARYINGS = """
#ifdef PER_FRAGMENT
VARYING vec3 I;
VARYING vec3 N;
#else
VARYING vec3 R;
VARYING vec3 TRed;
VARYING vec3 TGreen;
VARYING vec3 TBlue;
VARYING float reflectionFactor;
#endif
"""

_GLSL_VERTEX = """
void main() {                                         // C7E5v_dispersion
    vec3 n, incident;
    worldSpace(n, incident);
#ifdef PER_FRAGMENT
    I = incident;
    N = n;
#else
    R = cgReflect(incident, n);
    vec3 i = normalize(incident);
    TRed = cgRefract(i, n, etaRatio.x);
    TGreen = cgRefract(i, n, etaRatio.y);
    TBlue = cgRefract(i, n, etaRatio.z);
    reflectionFactor = reflectionCoefficient(i, n);
#endif
}
"""

_GLSL_FRAGMENT = """
out vec4 fragColor;
vec4 dispersed(vec3 r, vec3 tRed, vec3 tGreen, vec3 tBlue, float factor) {   // C7E6f
    vec4 reflectedColor = environment(r);
    vec4 refractedColor = vec4(environment(tRed).r, environment(tGreen).g,
                               environment(tBlue).b, 1.0);
    return mix(refractedColor, reflectedColor, factor);
}
void main() {
#ifdef PER_FRAGMENT
    vec3 n = normalize(N);
    vec3 i = normalize(I);
    fragColor = dispersed(cgReflect(I, n), cgRefract(i, n, etaRatio.x),
                          cgRefract(i, n, etaRatio.y), cgRefract(i, n, etaRatio.z),
                          reflectionCoefficient(i, n));
#else
    fragColor = dispersed(R, TRed, TGreen, TBlue, reflectionFactor);
#endif
}
"""


def dispersion_program(fresnel: str = "empirical", per_fragment: bool = False) -> Program:
    """C7E5v/C7E6f with the reflection factor ``fresnel`` ("empirical", "clamped",
    "exact"; per vertex), or everything ``per_fragment`` (empirical)."""
    if fresnel not in FRESNEL:
        raise ValueError(f"fresnel: expected one of {FRESNEL}, got {fresnel!r}")
    if per_fragment and fresnel != "empirical":
        raise ValueError("fresnel: the per-fragment variant uses the empirical factor")
    fragment = dispersion_per_fragment if per_fragment else C7E6f_dispersion
    defines: tuple[str, ...] = ("ENV_CUBE", f"FRESNEL_{fresnel.upper()}")
    defines += ("PER_FRAGMENT",) if per_fragment else ()
    return Program(partial(C7E5v_dispersion, fresnel=fresnel, per_fragment=bool(per_fragment)),
                   fragment, glsl=shaders(
                       defines, _GLSL_VARYINGS,
                       (CG_LIBRARY, WORLD_VERTEX, _FRESNEL_GLSL, _GLSL_VERTEX),
                       (CG_LIBRARY, ENVIRONMENT, _FRESNEL_GLSL, _GLSL_FRAGMENT)))

