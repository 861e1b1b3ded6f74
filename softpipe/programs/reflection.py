"""Environment-mapped reflection, the lecture's section 1 and Cg examples C7E1v/C7E2f::

    C7E1v_reflection:  R = reflect(I, N),  I = positionW - eyePositionW (not normalized)
    C7E2f_reflection:  color = lerp(tex2D(decalMap, texCoord), texCUBE(environmentMap, R),
                                    reflectivity)

:func:`~softpipe.programs.reflection_program` makes the variants, all from these pieces:

- ``environment``: "cube" (texCUBE, slide 1b), "latlong" (Blinn & Newell, slide 1a) or
  "spheremap" (slide 1c; R is taken into the sphere map's basis (h, u, f), so the map is
  right for the one view it was made for: the uniform ``sphereMapBasis``, rows h, u, f,
  f pointing from the sphere toward that viewer; GL's view matrix's upper 3x3);
- ``per_fragment``: False interpolates the per-vertex R, as Cg does; True interpolates I
  (affine in the position, so exact) and N, and reflects per fragment with N
  renormalized: the slide's "per-fragment gives better images";
- ``vertex_indices`` (lat-long and sphere map, per-vertex R): the map's (u, v) computed per
  vertex and interpolated, the cheap form the slide warns about: a triangle whose
  vertices map across the seam or around a pole (sphere map: across the rim) is wrong.

Uniforms: ``modelToWorld`` (4, 4), ``eyePositionW`` (3,), ``reflectivity``; textures
``decalMap`` (2D) and ``environmentMap`` (a CubeMap, or a lat-long / sphere-map Texture2D).
The environment is sampled at level 0 (texCUBE of a map without mipmaps); the decal with
its own filters and the exact derivatives of texCoord.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from functools import partial
from typing import Any

import numpy as np
from numba import njit

from ..cg import lerp, normalize, per_vertex, reflect
from ..textures.latlong import latlong_coords, texture_latlong
from ..textures.sampling import texture_2d, texture_2d_lod, texture_cube
from ..textures.spheremap import sphere_map_coords, texture_sphere_map
from . import uniforms as read
from .glsl import CG_LIBRARY, DECAL_LERP, ENVIRONMENT, WORLD_VERTEX, shaders
from .program import Program, VertexOutput, fragment_program
from .world_space import world_vertices

ENVIRONMENTS = ("cube", "latlong", "spheremap")


@njit(cache=True, inline="always", error_model="numpy")
def decal_lerp(decal_map, uv, uv_dx, uv_dy, other, amount):
    """lerp(tex2D(decalMap, uv), other, amount): the decal with its own filters."""
    decal = texture_2d(decal_map, uv[0], uv[1], uv_dx[0], uv_dx[1], uv_dy[0], uv_dy[1])
    return lerp(decal, other, amount)


@njit(cache=True, error_model="numpy")
def reflect_per_fragment(i, n):
    """R = reflect(I, normalize(N)) from the interpolated I and N."""
    return reflect(i, normalize(n))


_DECLARATION: dict[str, Any] = dict(uniforms={"reflectivity": ()},
                                    textures=("decalMap", "environmentMap"),
                                    derivatives=("texCoord",))


def _with_lookup(lookup, name: str, doc: str, per_fragment: bool):
    """C7E2f with the environment read by ``lookup(map, x, y, z)``, from R interpolated
    from the vertices or (``per_fragment``) from R = reflect(I, normalize(N)) of the
    interpolated I and N: each variant of the lookup and of where R is computed is this
    one body, declared under its own name."""
    fragment: Callable[..., Any]
    if per_fragment:
        def fragment(texCoord, I, N, texCoord_dx, texCoord_dy, reflectivity, decalMap,
                     environmentMap):
            r = reflect_per_fragment(I, N)
            reflected = lookup(environmentMap, r[0], r[1], r[2])
            return decal_lerp(decalMap, texCoord, texCoord_dx, texCoord_dy, reflected,
                              reflectivity)
        varyings = {"texCoord": 2, "I": 3, "N": 3}
    else:
        def fragment(texCoord, R, texCoord_dx, texCoord_dy, reflectivity, decalMap,
                     environmentMap):
            reflected = lookup(environmentMap, R[0], R[1], R[2])
            return decal_lerp(decalMap, texCoord, texCoord_dx, texCoord_dy, reflected,
                              reflectivity)
        varyings = {"texCoord": 2, "R": 3}
    fragment.__name__ = fragment.__qualname__ = name
    fragment.__doc__ = doc
    return fragment_program(varyings=varyings, **_DECLARATION)(fragment)


C7E2f_reflection = _with_lookup(
    texture_cube, "C7E2f_reflection", "C7E2f_reflection: lerp(decal, texCUBE(environmentMap, "
    "R), reflectivity).", per_fragment=False)
reflection_latlong = _with_lookup(
    texture_latlong, "reflection_latlong", "C7E2f with a lat-long map: (u, v) of the "
    "interpolated R per fragment (slide 1a).", per_fragment=False)
reflection_spheremap = _with_lookup(
    texture_sphere_map, "reflection_spheremap", "C7E2f with a sphere map: (u, v) of the "
    "interpolated R' (sphere-map space, 1c).", per_fragment=False)
reflection_per_fragment_cube = _with_lookup(
    texture_cube, "reflection_per_fragment_cube", "C7E2f with R = reflect(I, normalize(N)) "
    "per fragment, cube map.", per_fragment=True)
reflection_per_fragment_latlong = _with_lookup(
    texture_latlong, "reflection_per_fragment_latlong", "C7E2f with R = reflect(I, "
    "normalize(N)) per fragment, lat-long map.", per_fragment=True)
reflection_per_fragment_spheremap = _with_lookup(
    texture_sphere_map, "reflection_per_fragment_spheremap", "C7E2f with R' = reflect(I', "
    "normalize(N')) per fragment, sphere-map space.", per_fragment=True)


@fragment_program(varyings={"texCoord": 2, "envCoord": 2}, **_DECLARATION)
def reflection_vertex_indices(texCoord, envCoord, texCoord_dx, texCoord_dy, reflectivity,
                              decalMap, environmentMap):
    """C7E2f with the map's (u, v) computed per vertex and interpolated (slide 1a's
    warning: wrong across the seam and around the poles)."""
    reflected = texture_2d_lod(environmentMap, envCoord[0], envCoord[1], 0.0)
    return decal_lerp(decalMap, texCoord, texCoord_dx, texCoord_dy, reflected, reflectivity)


@njit(cache=True, error_model="numpy")
def _map_coords_rows(directions, spheremap):
    out = np.empty((directions.shape[0], 2))
    for row in range(directions.shape[0]):
        x, y, z = directions[row, 0], directions[row, 1], directions[row, 2]
        out[row] = sphere_map_coords(x, y, z) if spheremap else latlong_coords(x, y, z)
    return out


def C7E1v_reflection(attributes: Mapping[str, np.ndarray], uniforms: Mapping[str, object],
                     environment: str = "cube", per_fragment: bool = False,
                     vertex_indices: bool = False) -> VertexOutput:
    """C7E1v_reflection: oPosition, oTexCoord and R = reflect(I, N) per vertex; with
    ``per_fragment`` I and N instead, for the fragment program to reflect; with
    ``vertex_indices`` the environment map's (u, v) of R. For a sphere map, I and N (or R)
    are first rotated into the map's basis (h, u, f): R' = B R.

    Parameters
    ----------
    attributes : mapping of str to ndarray
        ``"position"`` (N, 4) float64; ``"normal"`` (N, 3) and ``"texcoord"`` (N, 2)
        where the mesh has them (else (0, 0, 1) and (0, 0)).
    uniforms : mapping of str to object
        ``modelViewProj`` (4, 4) (built in), ``modelToWorld`` (4, 4), ``eyePositionW``
        (3,), ``reflectivity``; for a sphere map ``sphereMapBasis`` (3, 3).
    environment, per_fragment, vertex_indices
        The variant (module docstring); :func:`~softpipe.programs.reflection_program` binds them.

    Returns
    -------
    VertexOutput
        Clip positions (N, 4) float64; varyings ``texCoord`` (N, 2) and ``R`` (N, 3),
        or with ``per_fragment`` ``I`` and ``N`` (N, 3), or with ``vertex_indices``
        ``envCoord`` (N, 2) in place of ``R``.
    """
    read.scalar(uniforms, "reflectivity")
    world = world_vertices(attributes, uniforms)
    incident, normal = world.incident, world.normal
    if environment == "spheremap":
        basis = read.array(uniforms, "sphereMapBasis", (3, 3))
        incident, normal = incident @ basis.T, normal @ basis.T
    varyings = {"texCoord": world.texcoord}
    if per_fragment:
        varyings.update(I=incident, N=normal)
    else:
        r = per_vertex(reflect, incident, normal)
        if vertex_indices:
            varyings["envCoord"] = _map_coords_rows(r, environment == "spheremap")
        else:
            varyings["R"] = r
    return VertexOutput(world.clip, varyings)


_FRAGMENT_PROGRAMS = {
    ("cube", False): C7E2f_reflection,
    ("latlong", False): reflection_latlong,
    ("spheremap", False): reflection_spheremap,
    ("cube", True): reflection_per_fragment_cube,
    ("latlong", True): reflection_per_fragment_latlong,
    ("spheremap", True): reflection_per_fragment_spheremap,
}


# -- the GLSL twin (softpipe.programs.glsl) ----------------------------------

_GLSL_VARYINGS = """
VARYING vec2 texCoord;
#if defined(PER_FRAGMENT)
VARYING vec3 I;
VARYING vec3 N;
#elif defined(VERTEX_INDICES)
VARYING vec2 envCoord;
#else
VARYING vec3 R;
#endif
"""

_GLSL_VERTEX = """
#ifdef ENV_SPHEREMAP
uniform mat3 sphereMapBasis;                          // rows h, u, f (slide 1c)
#endif
void main() {                                         // C7E1v_reflection
    vec3 n, incident;
    worldSpace(n, incident);
    texCoord = texcoord;
#ifdef ENV_SPHEREMAP
    incident = sphereMapBasis * incident;             // into sphere-map space: e', n'
    n = sphereMapBasis * n;
#endif
#if defined(PER_FRAGMENT)
    I = incident;
    N = n;
#elif defined(VERTEX_INDICES) && defined(ENV_LATLONG)
    envCoord = latlongCoords(cgReflect(incident, n));
#elif defined(VERTEX_INDICES)
    envCoord = sphereMapCoords(cgReflect(incident, n));
#else
    R = cgReflect(incident, n);
#endif
}
"""

_GLSL_FRAGMENT = """
uniform float reflectivity;
void main() {                                         // C7E2f_reflection
#if defined(PER_FRAGMENT)
    vec4 reflectedColor = environment(cgReflect(I, normalize(N)));
#elif defined(VERTEX_INDICES)
    vec4 reflectedColor = textureLod(environmentMap, envCoord, 0.0);
#else
    vec4 reflectedColor = environment(R);
#endif
    fragColor = decalLerp(reflectedColor, reflectivity);
}
"""


def reflection_program(environment: str = "cube", per_fragment: bool = False,
                       vertex_indices: bool = False) -> Program:
    """The reflection program's variant (module docstring): ``environment`` "cube",
    "latlong" or "spheremap"; R per vertex (Cg) or ``per_fragment``; for lat-long and
    sphere maps with R per vertex, ``vertex_indices`` interpolates the map's (u, v)."""
    if environment not in ENVIRONMENTS:
        raise ValueError(f"environment: expected one of {ENVIRONMENTS}, got {environment!r}")
    if vertex_indices and (environment == "cube" or per_fragment):
        raise ValueError("vertex_indices: only for a lat-long or sphere map with R per vertex "
                         "(per_fragment=False)")
    fragment = (reflection_vertex_indices if vertex_indices
                else _FRAGMENT_PROGRAMS[environment, bool(per_fragment)])
    vertex = partial(C7E1v_reflection, environment=environment,
                     per_fragment=bool(per_fragment), vertex_indices=bool(vertex_indices))
    defines: tuple[str, ...] = (f"ENV_{environment.upper()}",)
    defines += ("PER_FRAGMENT",) if per_fragment else ()
    defines += ("VERTEX_INDICES",) if vertex_indices else ()
    return Program(vertex, fragment, glsl=shaders(
        defines, _GLSL_VARYINGS, (CG_LIBRARY, WORLD_VERTEX, _GLSL_VERTEX),
        (CG_LIBRARY, ENVIRONMENT, DECAL_LERP, _GLSL_FRAGMENT)))
