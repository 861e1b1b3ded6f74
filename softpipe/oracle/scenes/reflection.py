"""Environment-mapped reflection (C7E1v/C7E2f, slides 1a-1c): cube-map face selection
and the decal lerp."""

from __future__ import annotations

import numpy as np

from softpipe.shapes import wall
from softpipe.textures import checker_decal

from ..scene import ProgramSpec, Scene
from . import common, golden

EYE = (0.9, 0.7, 3.4)


def _sphere_scene(name: str, description: str, probes: tuple[str, ...],
                  program: ProgramSpec, reflectivity: float) -> Scene:
    uniforms = {"modelToWorld": np.eye(4).tolist(), "eyePositionW": list(EYE),
                "reflectivity": reflectivity}
    calls = [*common.clear(), *common.camera(EYE), ("enable", "DEPTH_TEST"),
             ("enable", "CULL_FACE"),
             ("draw", {"mesh": "sphere", "program": "reflect", "uniforms": uniforms,
                       "textures": {"environmentMap": "environment", "decalMap": "decal"},
                       "label": "drawSphere"})]
    return Scene(name, description, probes, common.SIZE, common.SIZE, calls,
                 meshes={"sphere": common.icosphere()},
                 textures={"environment": common.environment(), "decal": checker_decal(64, 8)},
                 programs={"reflect": program})


@golden
def reflection_cube_per_vertex() -> Scene:
    return _sphere_scene(
        "reflection-cube-per-vertex",
        "A sphere reflecting the courtyard cube map, R per vertex (C7E1v), 70% reflective.",
        ("reflection", "cube-face", "decal-lerp"),
        ProgramSpec("reflection_program", {"environment": "cube"}), 0.7)


@golden
def reflection_cube_per_fragment() -> Scene:
    return _sphere_scene(
        "reflection-cube-per-fragment",
        "The same sphere with R computed per fragment from interpolated I and N.",
        ("reflection", "cube-face", "decal-lerp"),
        ProgramSpec("reflection_program", {"environment": "cube", "per_fragment": True}),
        0.7)


@golden
def reflection_cube_quad() -> Scene:
    """Two large triangles: per-vertex R interpolated over a whole mirror, where any
    change of the per-vertex vectors (normalizing I, which Cg does not) moves the whole
    picture, not only a sub-pixel band as on the fine sphere."""
    eye = (0.4, 0.9, 2.6)
    uniforms = {"modelToWorld": np.eye(4).tolist(), "eyePositionW": list(eye),
                "reflectivity": 1.0}
    calls = [*common.clear(), *common.camera(eye), ("enable", "DEPTH_TEST"),
             ("draw", {"mesh": "mirror", "program": "reflect", "uniforms": uniforms,
                       "textures": {"environmentMap": "environment", "decalMap": "decal"},
                       "label": "drawMirror"})]
    return Scene("reflection-cube-quad",
                 "A square mirror of two triangles, R per vertex (C7E1v) interpolated "
                 "across each, fully reflective: the courtyard fills the square.",
                 ("reflection", "cube-face", "interpolation"), common.SIZE, common.SIZE,
                 calls, meshes={"mirror": wall(1.0)},
                 textures={"environment": common.environment(),
                           "decal": checker_decal(64, 8)},
                 programs={"reflect": ProgramSpec("reflection_program",
                                                  {"environment": "cube"})})
