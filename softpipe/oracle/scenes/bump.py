"""Bump mapping (the lecture's section 2, C8E1v_bumpWall/C8E2f_bumpSurf): the wall of a
height field's normal map, lit by a point light, with both normalizations of the light
vector (the normalization cube map and exact) and with and without specular."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from softpipe.shapes import wall
from softpipe.textures import CubeMap, Texture2D, normalization_cube_map
from softpipe.textures.normal_maps import normal_map_from_height

from ..scene import ProgramSpec, Scene
from . import common, golden

EYE = (0.9, -0.6, 2.1)
LIGHT = (0.6, 0.8, 1.2)
"""Object space = tangent space of the wall z = 0 (softpipe.shapes.wall)."""
LIGHTING = {"ambient": 0.1, "diffuseColor": [0.9, 0.8, 0.7],
            "specularColor": [0.5, 0.5, 0.5], "shininess": 24.0}


@lru_cache(maxsize=1)
def bumps() -> Texture2D:
    """The normal map of a 64 x 64 height field of sine bumps (3 x 2 and a diagonal 5)."""
    j, i = np.mgrid[:64, :64] / 64
    height = np.sin(2 * np.pi * 3 * i) * np.cos(2 * np.pi * 2 * j) + 0.5 * np.sin(
        2 * np.pi * 5 * (i + j))
    return normal_map_from_height(height, scale=2.0)


def bump_scene(name: str, description: str, normalize: str, specular: bool) -> Scene:
    uniforms = {"lightPosition": list(LIGHT), "eyePosition": list(EYE),
                **(LIGHTING if specular else {})}
    textures = {"normalMap": "bumps"}
    if normalize == "cube":
        textures["normalizeCube"] = "normalize-cube"
    calls = [*common.clear(0.05, 0.05, 0.05), *common.camera(EYE, fovy=60.0),
             ("enable", "DEPTH_TEST"), ("enable", "CULL_FACE"),
             ("draw", {"mesh": "wall", "program": "bump", "uniforms": uniforms,
                       "textures": textures, "label": "drawWall"})]
    all_textures: dict[str, Texture2D | CubeMap] = {"bumps": bumps()}
    if normalize == "cube":
        all_textures["normalize-cube"] = normalization_cube_map(32)
    return Scene(name, description,
                 ("bump", f"normalize-{normalize}", "specular" if specular else "diffuse"),
                 common.SIZE, common.SIZE, tuple(calls), meshes={"wall": wall(1.0, cells=4)},
                 textures=all_textures,
                 programs={"bump": ProgramSpec("bump_program", {"normalize": normalize,
                                                                "specular": specular})})


@golden
def bump_cube_diffuse() -> Scene:
    return bump_scene(
        "bump-cube-diffuse",
        "The bump wall seen obliquely, diffuse dot(normal, light) with the light vector "
        "normalized by the 32-texel normalization cube map (C8E2f): bumps lit from the "
        "upper right over the whole wall.", "cube", False)


@golden
def bump_exact_diffuse() -> Scene:
    return bump_scene(
        "bump-exact-diffuse",
        "The bump wall, diffuse, the light vector normalized exactly per fragment.",
        "exact", False)


@golden
def bump_cube_specular() -> Scene:
    return bump_scene(
        "bump-cube-specular",
        "The bump wall with diffuse + specular (shininess 24), L and H normalized by the "
        "cube map: highlights on the bumps' slopes facing the half-angle vector.",
        "cube", True)


@golden
def bump_exact_specular() -> Scene:
    return bump_scene(
        "bump-exact-specular",
        "The bump wall with diffuse + specular, L and H normalized exactly.", "exact", True)
