"""Bump mapping with a normal map, the lecture's section 2 and Cg examples C8E1v/C8E2f.

    C8E1v_bumpWall:  oPosition = modelViewProj * position;  oTexCoord = texCoord;
                     lightDirection = lightPosition - position.xyz  (object space)
    C8E2f_bumpSurf:  expand(v) = (v - 0.5) * 2;
                     light = expand(texCUBE(normalizeCube, lightDirection).xyz);
                     normal = expand(tex2D(normalMap, normalMapTexCoord).xyz);
                     color = dot(normal, light)

The wall is flat, so object space is its tangent space (u = +x, v = +y, n = +z:
:func:`softpipe.shapes.wall`) and the normal map's normals need no transform. As in Cg
the scalar dot(normal, light) fills all four components (alpha too); negative values
are clamped to 0 by the unorm8 framebuffer. :func:`~softpipe.programs.bump_program` makes
the variants:

- ``normalize``: "cube", the normalization cube map (C8E2f;
  :func:`softpipe.textures.normalization_cube_map`), or "exact" (normalize per fragment;
  then no cube map is bound);
- ``specular``: diffuse + specular, ``color = diffuseColor (ambient + max(n.l, 0)) +
  specularColor max(n.h, 0)^shininess`` (specular only where n.l > 0), with the half-angle
  vector h = normalize(normalize(L) + normalize(E)) per vertex from the uniform
  ``eyePosition`` (object space), normalized again per fragment like L.

Normal maps come from ``softpipe.textures.normal_maps``; a static diffuse result can
be baked once with :func:`softpipe.lecture.bake`.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import partial
from typing import Any

import numpy as np
from numba import njit

from ..cg import dot, normalize, per_vertex
from ..textures.sampling import texture_2d, texture_cube
from . import uniforms as read
from .glsl import shaders
from .program import Program, VertexOutput, fragment_program

NORMALIZATIONS = ("cube", "exact")


@njit(cache=True, error_model="numpy")
def expand(c):
    """expand(v) = (v - 0.5) * 2 of an RGB(A) texel's first three components."""
    return ((c[0] - 0.5) * 2.0, (c[1] - 0.5) * 2.0, (c[2] - 0.5) * 2.0)


@njit(cache=True, inline="always", error_model="numpy")
def map_normal(normal_map, uv, uv_dx, uv_dy):
    """normal = expand(tex2D(normalMap, uv)), filtered with uv's derivatives."""
    return expand(texture_2d(normal_map, uv[0], uv[1], uv_dx[0], uv_dx[1], uv_dy[0], uv_dy[1]))


@njit(cache=True, inline="always", error_model="numpy")
def cube_normalized(normalize_cube, v):
    """expand(texCUBE(normalizeCube, v)): v normalized to within a texel's angle."""
    return expand(texture_cube(normalize_cube, v[0], v[1], v[2]))


@njit(cache=True, error_model="numpy")
def diffuse_specular(n, light, half, ambient, diffuse_color, specular_color, shininess):
    """diffuseColor (ambient + max(n.l, 0)) + specularColor [n.l > 0] max(n.h, 0)^s."""
    diffuse = max(dot(n, light), 0.0)
    specular = max(dot(n, half), 0.0) ** shininess if diffuse > 0.0 else 0.0
    return (diffuse_color[0] * (ambient + diffuse) + specular_color[0] * specular,
            diffuse_color[1] * (ambient + diffuse) + specular_color[1] * specular,
            diffuse_color[2] * (ambient + diffuse) + specular_color[2] * specular, 1.0)


_VARYINGS = {"normalMapTexCoord": 2, "lightDirection": 3}
_SPECULAR_VARYINGS = {**_VARYINGS, "halfAngle": 3}
_SPECULAR_UNIFORMS = {"ambient": (), "diffuseColor": (3,), "specularColor": (3,),
                      "shininess": ()}
_DERIVATIVES = ("normalMapTexCoord",)


@fragment_program(varyings=_VARYINGS, textures=("normalMap", "normalizeCube"),
                  derivatives=_DERIVATIVES)
def C8E2f_bumpSurf(normalMapTexCoord, lightDirection, normalMapTexCoord_dx,
                   normalMapTexCoord_dy, normalMap, normalizeCube):
    """C8E2f_bumpSurf: dot(expand(normal map), expand(texCUBE(normalizeCube, L)))."""
    d = dot(map_normal(normalMap, normalMapTexCoord, normalMapTexCoord_dx,
                       normalMapTexCoord_dy), cube_normalized(normalizeCube, lightDirection))
    return d, d, d, d


@fragment_program(varyings=_VARYINGS, textures=("normalMap",), derivatives=_DERIVATIVES)
def bump_surf_exact(normalMapTexCoord, lightDirection, normalMapTexCoord_dx,
                    normalMapTexCoord_dy, normalMap):
    """C8E2f_bumpSurf with the light vector normalized exactly per fragment."""
    d = dot(map_normal(normalMap, normalMapTexCoord, normalMapTexCoord_dx,
                       normalMapTexCoord_dy), normalize(lightDirection))
    return d, d, d, d


@fragment_program(varyings=_SPECULAR_VARYINGS, uniforms=_SPECULAR_UNIFORMS,
                  textures=("normalMap", "normalizeCube"), derivatives=_DERIVATIVES)
def bump_specular(normalMapTexCoord, lightDirection, halfAngle, normalMapTexCoord_dx,
                  normalMapTexCoord_dy, ambient, diffuseColor, specularColor, shininess,
                  normalMap, normalizeCube):
    """Diffuse + specular bump lighting, L and h through the normalization cube map."""
    n = map_normal(normalMap, normalMapTexCoord, normalMapTexCoord_dx, normalMapTexCoord_dy)
    return diffuse_specular(n, cube_normalized(normalizeCube, lightDirection),
                            cube_normalized(normalizeCube, halfAngle), ambient,
                            diffuseColor, specularColor, shininess)


@fragment_program(varyings=_SPECULAR_VARYINGS, uniforms=_SPECULAR_UNIFORMS,
                  textures=("normalMap",), derivatives=_DERIVATIVES)
def bump_specular_exact(normalMapTexCoord, lightDirection, halfAngle, normalMapTexCoord_dx,
                        normalMapTexCoord_dy, ambient, diffuseColor, specularColor,
                        shininess, normalMap):
    """Diffuse + specular bump lighting, L and h normalized exactly per fragment."""
    n = map_normal(normalMap, normalMapTexCoord, normalMapTexCoord_dx, normalMapTexCoord_dy)
    return diffuse_specular(n, normalize(lightDirection), normalize(halfAngle), ambient,
                            diffuseColor, specularColor, shininess)


def C8E1v_bumpWall(attributes: Mapping[str, np.ndarray], uniforms: Mapping[str, Any],
                   specular: bool = False) -> VertexOutput:
    """C8E1v_bumpWall: oPosition, oTexCoord, lightDirection = lightPosition - position.xyz;
    with ``specular`` also the half-angle vector toward ``eyePosition``.

    Parameters
    ----------
    attributes : mapping of str to ndarray
        ``"position"`` (N, 4) float64 (object space = tangent space, w = 1);
        ``"texcoord"`` (N, 2) where the mesh has it (else (0, 0)).
    uniforms : mapping of str to object
        ``modelViewProj`` (4, 4) (built in), ``lightPosition`` (3,) in object space;
        with ``specular`` also ``eyePosition`` (3,), ``ambient``, ``diffuseColor`` (3,),
        ``specularColor`` (3,), ``shininess`` >= 0.
    specular : bool
        The variant (module docstring); :func:`~softpipe.programs.bump_program` binds it.

    Returns
    -------
    VertexOutput
        Clip positions (N, 4) float64; varyings ``normalMapTexCoord`` (N, 2),
        ``lightDirection`` (N, 3) and with ``specular`` ``halfAngle`` (N, 3), unit length.
    """
    light = read.array(uniforms, "lightPosition", (3,))
    position = attributes["position"]
    texcoord = attributes.get("texcoord")
    if texcoord is None:
        texcoord = np.zeros((len(position), 2))
    to_light = light - position[:, :3]
    varyings = {"normalMapTexCoord": np.ascontiguousarray(texcoord, dtype=np.float64),
                "lightDirection": to_light}
    if specular:
        read.scalar(uniforms, "ambient")
        read.array(uniforms, "diffuseColor", (3,))
        read.array(uniforms, "specularColor", (3,))
        read.scalar(uniforms, "shininess", minimum=0.0)
        to_eye = read.array(uniforms, "eyePosition", (3,)) - position[:, :3]
        varyings["halfAngle"] = per_vertex(normalize, per_vertex(normalize, to_light)
                                           + per_vertex(normalize, to_eye))
    return VertexOutput(position @ uniforms["modelViewProj"].T, varyings)


_FRAGMENT_PROGRAMS = {("cube", False): C8E2f_bumpSurf, ("exact", False): bump_surf_exact,
                      ("cube", True): bump_specular, ("exact", True): bump_specular_exact}


# -- the GLSL twin (softpipe.programs.glsl) ----------------------------------

_GLSL_VARYINGS = """
VARYING vec2 normalMapTexCoord;
VARYING vec3 lightDirection;
#ifdef SPECULAR
VARYING vec3 halfAngle;
#endif
"""

_GLSL_VERTEX = """
in vec4 position;
in vec2 texcoord;
uniform mat4 modelViewProj;
uniform vec3 lightPosition;                           // object space
#ifdef SPECULAR
uniform vec3 eyePosition;                             // object space
#endif
void main() {                                         // C8E1v_bumpWall
    gl_Position = modelViewProj * position;
    normalMapTexCoord = texcoord;
    lightDirection = lightPosition - position.xyz;
#ifdef SPECULAR
    halfAngle = normalize(normalize(lightDirection) + normalize(eyePosition - position.xyz));
#endif
}
"""

_GLSL_FRAGMENT = """
uniform sampler2D normalMap;
out vec4 fragColor;
vec3 expand(vec3 v) { return (v - 0.5) * 2.0; }
#ifdef NORMALIZE_CUBE
uniform samplerCube normalizeCube;
vec3 unitVector(vec3 v) { return expand(textureLod(normalizeCube, v, 0.0).xyz); }
#else
vec3 unitVector(vec3 v) { return normalize(v); }
#endif
#ifdef SPECULAR
uniform float ambient;
uniform vec3 diffuseColor;
uniform vec3 specularColor;
uniform float shininess;
#endif
void main() {                                         // C8E2f_bumpSurf
    vec3 normal = expand(texture(normalMap, normalMapTexCoord).xyz);
    vec3 light = unitVector(lightDirection);
#ifdef SPECULAR
    float diffuse = max(dot(normal, light), 0.0);
    float specular = diffuse > 0.0 ? pow(max(dot(normal, unitVector(halfAngle)), 0.0),
                                         shininess) : 0.0;
    fragColor = vec4(diffuseColor * (ambient + diffuse) + specularColor * specular, 1.0);
#else
    fragColor = vec4(dot(normal, light));
#endif
}
"""


def bump_program(normalize: str = "cube", specular: bool = False) -> Program:
    """C8E1v/C8E2f with the light vector normalized by ``normalize`` ("cube" or "exact"),
    diffuse only (Cg) or with ``specular`` (module docstring)."""
    if normalize not in NORMALIZATIONS:
        raise ValueError(f"normalize: expected one of {NORMALIZATIONS}, got {normalize!r}")
    defines = ("NORMALIZE_CUBE",) * (normalize == "cube") + ("SPECULAR",) * bool(specular)
    return Program(partial(C8E1v_bumpWall, specular=bool(specular)),
                   _FRAGMENT_PROGRAMS[normalize, bool(specular)],
                   glsl=shaders(defines, _GLSL_VARYINGS, (_GLSL_VERTEX,), (_GLSL_FRAGMENT,)))
