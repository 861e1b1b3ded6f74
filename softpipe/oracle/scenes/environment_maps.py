"""Environment-map lookups at their hard cases (the lecture's section 1, GL 4.6 8.13):
cube-map face selection across face edges and corners, the lat-long seam and poles, the
sphere map's rim and singular direction. A fully reflective icosphere shows every
direction of the map at once."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from softpipe import transforms
from softpipe.constants import LINEAR, NEAREST
from softpipe.textures import CubeMap, Texture2D, checker_decal, cube_to_sphere_map, latlong_texture

from ..scene import ProgramSpec, Scene
from . import common, golden

FACE_COLORS = np.array([[0.9, 0.15, 0.1], [0.1, 0.8, 0.85], [0.15, 0.75, 0.15],
                        [0.8, 0.2, 0.8], [0.15, 0.25, 0.9], [0.9, 0.85, 0.1]])
"""+X red, -X cyan, +Y green, -Y magenta, +Z blue, -Z yellow: the face a lookup chose is
its colour."""

FRONT_EYE = (0.9, 0.7, 3.4)
"""The reflection scenes' eye (reflection.py's): the centre reflects near +z."""

CORNER_EYE = (2.0, 2.0, 2.0)
"""On the diagonal: the sphere's centre reflects the +X+Y+Z corner, a three-face tie."""

LATLONG_EYE = (0.6, 0.45, 3.4)
"""Near +z, the lat-long pole axis: the pole reflects near the centre, the seam (y = 0,
x > 0: u = atan2(y, x) / 2 pi wraps at 0) runs from it to the right rim."""

SPHEREMAP_VIEWER = (-1.2, -0.4, -3.4)
"""The viewer the sphere map is made for: nearly opposite the camera, so the map's
singular direction (away from that viewer) reflects near the visible sphere's centre."""


@lru_cache(maxsize=3)
def face_cube(filter_name: str = "NEAREST", cells: int = 4, grey: bool = False) -> CubeMap:
    """Six faces of distinct colours (or all white, ``grey``), each a ``cells`` x
    ``cells`` checker of full and 55% brightness (10% when grey), 4 texels a square."""
    size = 4 * cells
    cell = np.arange(size) // 4
    shade = np.where((cell[:, None] + cell[None, :]) % 2, 0.1 if grey else 0.55, 1.0)
    colors = np.ones_like(FACE_COLORS) if grey else FACE_COLORS
    faces = colors[:, None, None, :] * shade[None, :, :, None]
    chosen = {"NEAREST": NEAREST, "LINEAR": LINEAR}[filter_name]
    return CubeMap(faces.astype(np.float32), min_filter=chosen, mag_filter=chosen)


@lru_cache(maxsize=1)
def latlong_ramp(width: int = 64, height: int = 32) -> Texture2D:
    """A lat-long map whose red rises with u from 0 to 1 (so the seam at u = 0 / 1 is a
    jump), green with v, and an 8 x 4 checker in blue (so a pole's every u differs)."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    checker = ((np.arange(width)[None, :] * 8 // width
                + np.arange(height)[:, None] * 4 // height) % 2).astype(float)
    image = np.stack([np.broadcast_to(u[None, :], (height, width)),
                      np.broadcast_to(v[:, None], (height, width)),
                      0.2 + 0.6 * checker], axis=-1)
    return latlong_texture(image.astype(np.float32))


def spheremap_basis() -> np.ndarray:
    """Rows h, u, f of SPHEREMAP_VIEWER looking at the origin (its view matrix's 3x3)."""
    return transforms.look_at(SPHEREMAP_VIEWER, (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))[:3, :3]


@lru_cache(maxsize=1)
def sphere_map() -> Texture2D:
    """The face cube as a 32-texel sphere map for SPHEREMAP_VIEWER: coarse, so the ring of
    rim texels (within about 40 degrees of the singular direction) is large."""
    return cube_to_sphere_map(face_cube("LINEAR"), 32, spheremap_basis())


def mirror_sphere(name: str, description: str, probes: tuple[str, ...], eye,
                  program: ProgramSpec, environment, extra_uniforms=None) -> Scene:
    """A fully reflective icosphere (reflectivity 1: the decal is bound but has no
    weight) at the origin, seen from ``eye``."""
    uniforms = {"modelToWorld": np.eye(4).tolist(), "eyePositionW": list(map(float, eye)),
                "reflectivity": 1.0, **(extra_uniforms or {})}
    calls = [*common.clear(0.05, 0.05, 0.05), *common.camera(eye), ("enable", "DEPTH_TEST"),
             ("enable", "CULL_FACE"),
             ("draw", {"mesh": "sphere", "program": "reflect", "uniforms": uniforms,
                       "textures": {"environmentMap": "environment", "decalMap": "decal"},
                       "label": "drawSphere"})]
    return Scene(name, description, probes, common.SIZE, common.SIZE, tuple(calls),
                 meshes={"sphere": common.icosphere()},
                 textures={"environment": environment, "decal": checker_decal(64, 8)},
                 programs={"reflect": program})


@golden
def cube_faces_nearest() -> Scene:
    return mirror_sphere(
        "cube-faces-nearest",
        "A mirror sphere seen along the diagonal reflects all six faces of a NEAREST "
        "face-coloured cube map, R per fragment; the centre is the three-face corner tie "
        "and the face edges are the curves where the colour changes (GL 4.6 8.13).",
        ("reflection", "cube-face", "cube-tie", "nearest"), CORNER_EYE,
        ProgramSpec("reflection_program", {"environment": "cube", "per_fragment": True}),
        face_cube("NEAREST"))


@golden
def cube_faces_linear() -> Scene:
    return mirror_sphere(
        "cube-faces-linear",
        "The same mirror sphere from the front, R per vertex, in a LINEAR face-coloured "
        "cube map: filtering clamps at each face's edge (not seamless), so the face "
        "boundaries stay sharp curves across the sphere.",
        ("reflection", "cube-face", "cube-tie", "linear"), FRONT_EYE,
        ProgramSpec("reflection_program", {"environment": "cube"}), face_cube("LINEAR"))


def _latlong(name: str, description: str, options: dict) -> Scene:
    return mirror_sphere(name, description, ("reflection", "latlong-seam", "latlong-pole"),
                         LATLONG_EYE, ProgramSpec("reflection_program",
                                                  {"environment": "latlong", **options}),
                         latlong_ramp())


@golden
def latlong_seam_per_vertex() -> Scene:
    return _latlong(
        "latlong-seam-per-vertex",
        "A mirror sphere in a lat-long ramp map, R per vertex: the +z pole reflects near "
        "the centre (every u meets there) and the seam (red jumps from 1 to 0) runs from "
        "it to the right rim.", {})


@golden
def latlong_seam_per_fragment() -> Scene:
    return _latlong(
        "latlong-seam-per-fragment",
        "The lat-long ramp sphere with R per fragment: the seam is a sharp line from the "
        "pole near the centre to the right rim.", {"per_fragment": True})


@golden
def latlong_seam_vertex_indices() -> Scene:
    return _latlong(
        "latlong-seam-vertex-indices",
        "The lat-long ramp sphere with (u, v) per vertex: the triangles across the seam "
        "interpolate u over the whole map (a band of wrong colour along the seam) and "
        "those around the pole fan out (the slide's warning).", {"vertex_indices": True})


def _spheremap(name: str, description: str, options: dict) -> Scene:
    return mirror_sphere(name, description, ("reflection", "spheremap-rim"), FRONT_EYE,
                         ProgramSpec("reflection_program",
                                     {"environment": "spheremap", **options}),
                         sphere_map(), {"sphereMapBasis": spheremap_basis().tolist()})


@golden
def spheremap_rim_per_vertex() -> Scene:
    return _spheremap(
        "spheremap-rim-per-vertex",
        "A mirror sphere in a sphere map made for another viewer (R per vertex): the "
        "map's rim is a ring on the visible side around the singular direction r' = (0, "
        "0, -1) near the centre, where all of the map's edge meets.", {})


@golden
def spheremap_rim_per_fragment() -> Scene:
    return _spheremap(
        "spheremap-rim-per-fragment",
        "The sphere-map sphere with R per fragment: the rim ring and the singular point "
        "inside it, exact per pixel.", {"per_fragment": True})
