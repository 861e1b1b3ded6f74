"""Perturbed copies of a scene, the data the check's envelopes are rendered from
(docs/oracle.md, "The check"): each transform is a pure function ``Scene -> Scene`` that
moves one quantity by as much as GL's precision rules let an implementation move it.

- :func:`shifted`: every vertex moved by a fraction of a pixel in window space (GL 4.6
  section 14.6.1: a rasterizer snaps vertices to its subpixel grid, ``GL_SUBPIXEL_BITS``
  >= 4);
- :func:`with_uniform_offsets`: the eye and light position uniforms moved (a lookup's tie
  at a texel or cube-face boundary is decided by the last bits of a direction);
- :func:`with_scaled_uniforms`: ``etaRatio`` scaled (GLSL 4.60 section 4.7.1: a float
  operation is exact to about 1e-5 relative, which moves the TIR boundary);
- :func:`with_lod_bias`: every mipmapped texture's LOD bias set (GL 4.6 section 8.14.1:
  lambda's approximation is "implementation-dependent" within rules; llvmpipe's log2 is
  up to 0.044 off).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from softpipe.context import matrix_argument
from softpipe.textures import CubeMap, Texture2D

from .scene import Scene, enumerant

POSITION_UNIFORMS = ("eyePositionW", "eyePosition", "lightPosition")
"""The uniforms that hold a point whose last bits decide a lookup tie."""

SCALED_UNIFORMS = ("etaRatio",)
"""The uniforms (float or vec3) whose relative rounding moves the TIR boundary."""


def shifted(scene: Scene, dx: float, dy: float) -> Scene:
    """``scene`` drawn ``dx`` pixels right and ``dy`` pixels up: NDC translated by
    ``(2 dx / w, 2 dy / h)`` for the viewport ``w`` x ``h`` in effect, as the first factor
    of every PROJECTION matrix (after each ``load_identity`` a ``mult_matrix``; a
    ``load_matrix(M)`` becomes ``load_matrix(T M)``; and the initial identity too)."""
    for name, value in (("dx", dx), ("dy", dy)):
        if not isinstance(value, (int, float)) or not np.isfinite(value):
            raise TypeError(f"{name}: expected a finite number of pixels, got {value!r}")
    viewport = (scene.width, scene.height)
    mode = "MODELVIEW"

    def translation() -> np.ndarray:
        matrix = np.eye(4)
        matrix[0, 3], matrix[1, 3] = 2.0 * dx / viewport[0], 2.0 * dy / viewport[1]
        return matrix

    calls: list[tuple] = [("matrix_mode", "PROJECTION"),
                          ("mult_matrix", translation().tolist()),
                          ("matrix_mode", "MODELVIEW")]
    for call in scene.calls:
        name = call[0]
        if name == "viewport":
            viewport = (call[3], call[4])
        elif name == "matrix_mode":
            mode = "PROJECTION" if enumerant(scene.name, call[1]) == enumerant(
                scene.name, "PROJECTION") else "MODELVIEW"
        if mode == "PROJECTION" and name == "load_matrix":
            calls.append(("load_matrix", (translation() @ matrix_argument(call[1])).tolist()))
            continue
        calls.append(call)
        if mode == "PROJECTION" and name == "load_identity":
            calls.append(("mult_matrix", translation().tolist()))
    return dataclasses.replace(scene, calls=tuple(calls))


def with_uniform_offsets(scene: Scene, axis: int, sign: float,
                         relative: float = 1e-4) -> Scene:
    """``scene`` with each position uniform (:data:`POSITION_UNIFORMS`, in every draw)
    moved by ``sign * relative * |p|`` along ``axis`` (0, 1, 2: x, y, z; ``|p|`` the length
    of its x, y, z, its distance from the world's origin, where the scenes' objects are)."""
    if axis not in (0, 1, 2):
        raise ValueError(f"axis: expected 0, 1 or 2, got {axis!r}")

    def moved(value: Any) -> Any:
        point = np.array(value, dtype=float)
        point[axis] += sign * relative * float(np.linalg.norm(point[:3]))
        return point.tolist()
    return _with_uniforms(scene, POSITION_UNIFORMS, moved)


def with_scaled_uniforms(scene: Scene, factor: float,
                         names: tuple[str, ...] = SCALED_UNIFORMS) -> Scene:
    """``scene`` with each of the uniforms ``names`` (float or vector) times ``factor``."""
    return _with_uniforms(scene, names, lambda value: (np.asarray(value, float)
                                                       * factor).tolist())


def uses_uniform(scene: Scene, names: tuple[str, ...]) -> bool:
    """True when a draw of ``scene`` sets one of the uniforms ``names``."""
    return any(name in (draw.get("uniforms") or {}) for draw in scene.draws for name in names)


def mipmapped_textures(scene: Scene) -> list[str]:
    """The names of ``scene``'s textures whose minification filter reads mip levels."""
    return [name for name, texture in scene.textures.items() if texture.mipmapped]


def with_lod_bias(scene: Scene, bias: float) -> Scene:
    """``scene`` with ``bias`` added to every mipmapped texture's LOD bias (a new texture
    of the same texels and sampler state; GL 4.6 section 8.14.1 adds it to lambda)."""
    textures: dict[str, Texture2D | CubeMap] = dict(scene.textures)
    for name in mipmapped_textures(scene):
        texture = textures[name]
        if isinstance(texture, CubeMap):
            textures[name] = CubeMap(texture.faces, texture.min_filter, texture.mag_filter,
                                     texture.seamless, lod_bias=texture.lod_bias + bias)
        else:
            textures[name] = Texture2D(texture.levels[0], texture.wrap_s, texture.wrap_t,
                                       texture.min_filter, texture.mag_filter,
                                       lod_bias=texture.lod_bias + bias)
    return dataclasses.replace(scene, textures=textures)


def _with_uniforms(scene: Scene, names: tuple[str, ...],
                   change: Callable[[Any], Any]) -> Scene:
    """``scene`` with ``change(value)`` for each of the uniforms ``names`` of every draw."""
    calls = []
    for call in scene.calls:
        if call[0] == "draw" and any(name in (call[1].get("uniforms") or {})
                                     for name in names):
            uniforms: Mapping[str, Any] = call[1]["uniforms"]
            call = ("draw", {**call[1], "uniforms": {
                key: change(value) if key in names else value
                for key, value in uniforms.items()}})
        calls.append(call)
    return dataclasses.replace(scene, calls=tuple(calls))


REFRACTING = ("refraction_program", "dispersion_program")
"""The program factories whose T is Cg's ``refract``: the zero vector under total
internal reflection, a cube lookup GL leaves undefined."""


def refracted_cube_maps(scene: Scene) -> list[str]:
    """The cube maps that a refracting program of ``scene`` looks up where its T may be 0:
    a draw whose ``etaRatio`` (a float, or any channel of a vec3) exceeds 1, the only
    case with total internal reflection (sin t = eta sin i > 1)."""
    refracting = {name for name, spec in scene.programs.items() if spec.factory in REFRACTING}
    return sorted({texture for draw in scene.draws if draw.get("program") in refracting
                   and np.max((draw.get("uniforms") or {}).get("etaRatio", 0.0)) > 1.0
                   for texture in draw.get("textures", {}).values()
                   if isinstance(scene.textures[texture], CubeMap)})


def with_marked_zero_lookup(scene: Scene, value: float) -> Scene:
    """``scene`` with the texels that the zero vector reads in softpipe (+Z's centre:
    ``softpipe.textures.sampling.cube_face``; the 2 x 2 centre texels, 1 x 1 or more for
    an odd side) set to ``value`` in every refracted cube map, at every mip level. The
    pixels that change read the zero vector (or a direction within a texel of +Z)."""
    textures: dict[str, Texture2D | CubeMap] = dict(scene.textures)
    for name in refracted_cube_maps(scene):
        texture = textures[name]
        assert isinstance(texture, CubeMap)
        faces = texture.faces.copy()
        centre = slice((texture.size - 1) // 2, texture.size // 2 + 1)
        faces[4, centre, centre, :3] = value
        textures[name] = CubeMap(faces, texture.min_filter, texture.mag_filter,
                                 texture.seamless)
    return dataclasses.replace(scene, textures=textures)
