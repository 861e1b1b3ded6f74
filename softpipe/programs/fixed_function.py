"""The fixed-function pipeline of OpenGL 1.x as the default pair of programs.

Vertex side: transform by the modelview and projection matrices and, with LIGHTING on,
the per-vertex lighting equation of the OpenGL 2.1 specification, section 2.14.1:

    c = e_m + a_m a_scene + sum_i att_i spot_i (a_m a_i + max(n.L_i, 0) d_m d_i
                                                + [n.L_i > 0] max(n.h_i, 0)^s_m s_m s_i)

with h_i = normalize(L_i + (0, 0, 1)) (non-local viewer), clamped to [0, 1]; its alpha is
the diffuse material alpha. The spec switches the specular term off only where n.L = 0;
softpipe, like Mesa's fixed-function programs (the LIT instruction), switches it off where
n.L <= 0. With LIGHTING off the colour is the vertex colour, else the current glColor.
Fragment side: the interpolated colour (Gouraud shading).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..state import Lighting
from .program import Program, VertexOutput, fragment_program


def _unit(vectors: np.ndarray) -> np.ndarray:
    """Vectors (last axis) scaled to unit length; zero vectors stay zero (GL leaves
    them undefined)."""
    length = np.sqrt(np.einsum("...i,...i->...", vectors, vectors))[..., None]
    return vectors * np.divide(1.0, length, out=np.zeros_like(length), where=length > 0)


def lit_colors(eye_positions: np.ndarray, eye_normals: np.ndarray,
               vertex_colors: np.ndarray, lighting: Lighting) -> np.ndarray:
    """GL 1.x lighting of N vertices (the module docstring's equation), in eye space.

    Material and light terms that do not vary per vertex stay (3,) vectors and
    broadcast; a directional light's L and h are one vector for all vertices.

    Parameters
    ----------
    eye_positions : (N, 4) float64
        Homogeneous eye-space positions (read only for positional lights).
    eye_normals : (N, 3) float64
        Eye-space normals, used as given (a zero normal gets no diffuse or specular).
    vertex_colors : (N, 4) float64
        RGBA per vertex: the ambient and diffuse material with ``COLOR_MATERIAL`` on,
        else unused.
    lighting : softpipe.state.Lighting
        The lights, material and light model.

    Returns
    -------
    (N, 4) float64
        RGBA clamped to [0, 1]; alpha is the diffuse material's.
    """
    material = lighting.material
    if lighting.color_material:       # glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE)
        ambient_m = diffuse_m = vertex_colors
    else:
        ambient_m, diffuse_m = material.ambient, material.diffuse
    rgb = material.emission[:3] + ambient_m[..., :3] * lighting.model_ambient[:3]
    vertex = None                                         # eye-space points, when needed
    for light in lighting.lights:
        if not light.enabled:
            continue
        if light.position[3] == 0.0:                       # directional light
            to_light = _unit(light.position[:3])
            attenuation = 1.0
        else:
            if vertex is None:
                vertex = eye_positions[:, :3] / eye_positions[:, 3:4]
            offset = light.position[:3] / light.position[3] - vertex
            distance = np.sqrt(np.einsum("ij,ij->i", offset, offset))
            to_light = _unit(offset)
            attenuation = 1.0 / (light.constant_attenuation + light.linear_attenuation * distance
                                 + light.quadratic_attenuation * distance**2)
        spot: float | np.ndarray = 1.0
        if light.spot_cutoff != 180.0:
            cos_angle = -(to_light @ _unit(light.spot_direction))
            inside = cos_angle >= np.cos(np.radians(light.spot_cutoff))
            spot = np.where(inside, np.maximum(cos_angle, 0.0) ** light.spot_exponent, 0.0)
        half = _unit(to_light + np.array([0.0, 0.0, 1.0]))
        n_dot_l = eye_normals @ to_light if to_light.ndim == 1 else np.einsum(
            "ij,ij->i", eye_normals, to_light)
        n_dot_h = np.maximum(eye_normals @ half if half.ndim == 1 else np.einsum(
            "ij,ij->i", eye_normals, half), 0.0)
        specular = np.where(n_dot_l > 0.0, n_dot_h ** material.shininess, 0.0)
        term = (ambient_m[..., :3] * light.ambient[:3]
                + np.maximum(n_dot_l, 0.0)[:, None] * (diffuse_m[..., :3] * light.diffuse[:3])
                + specular[:, None] * (material.specular[:3] * light.specular[:3]))
        scale = attenuation * spot
        # mypy cannot narrow by np.ndim: scale is an array wherever it is indexed
        rgb = rgb + (scale[:, None] * term  # type: ignore[index]
                     if np.ndim(scale) else scale * term)
    out = np.empty((len(eye_positions), 4))
    out[:, :3] = rgb
    out[:, 3] = diffuse_m[..., 3]
    return np.clip(out, 0.0, 1.0, out=out)


def fixed_function_vertex(attributes: Mapping[str, np.ndarray],
                          uniforms: Mapping[str, Any]) -> VertexOutput:
    """glVertex through modelview and projection, glColor or GL 1.x lighting per vertex.

    Parameters
    ----------
    attributes : mapping of str to ndarray
        ``"position"`` (N, 4) float64; where the mesh has them ``"normal"`` (N, 3)
        (else GL's current normal (0, 0, 1)) and ``"color"`` (N, 4) (else the uniform
        ``color``).
    uniforms : mapping of str to object
        The built-ins: ``modelView``, ``modelViewProj`` (4, 4), ``normalMatrix`` (3, 3),
        ``color`` (4,) and ``lighting`` (:class:`softpipe.state.Lighting`).

    Returns
    -------
    VertexOutput
        Clip positions (N, 4) float64 and the varying ``color`` (N, 4) float64.
    """
    position = attributes["position"]
    n = len(position)
    colors = attributes.get("color")
    if colors is None:
        colors = np.broadcast_to(uniforms["color"], (n, 4))
    lighting: Lighting = uniforms["lighting"]
    if lighting.enabled:
        eye = position @ uniforms["modelView"].T
        normals = attributes.get("normal")
        if normals is None:                        # GL's current normal (0, 0, 1)
            normals = np.broadcast_to([0.0, 0.0, 1.0], (n, 3))
        normals = normals @ uniforms["normalMatrix"].T
        if lighting.normalize:
            normals = _unit(normals)
        colors = lit_colors(eye, normals, colors, lighting)
    clip = position @ uniforms["modelViewProj"].T
    return VertexOutput(clip, {"color": np.ascontiguousarray(colors, dtype=np.float64)})


@fragment_program(varyings={"color": 4})
def vertex_color(color):
    """The interpolated vertex colour (smooth shading)."""
    return color[0], color[1], color[2], color[3]


FIXED_FUNCTION = Program(fixed_function_vertex, vertex_color)
"""What ``Context.draw`` runs when no program is given."""
