"""What many golden scenes share: the camera calls, the reference sphere and the
procedural environment's cube map (made once per process)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import trimesh

from softpipe.lecture import procedural_environment, render_cube_map
from softpipe.mesh import Mesh
from softpipe.textures import CubeMap

SIZE = 96
"""The side of most scenes: small enough for the whole suite to run in seconds, large
enough for each probed effect to cover many pixels."""


def camera(eye, fovy: float = 40.0, near: float = 0.5, far: float = 20.0,
           center=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0), aspect: float = 1.0) -> list[tuple]:
    """gluPerspective on a fresh PROJECTION matrix, then gluLookAt on a fresh MODELVIEW."""
    return [("matrix_mode", "PROJECTION"), ("load_identity",),
            ("perspective", fovy, aspect, near, far),
            ("matrix_mode", "MODELVIEW"), ("load_identity",),
            ("look_at", list(map(float, eye)), list(map(float, center)),
             list(map(float, up)))]


def clear(red: float = 0.0, green: float = 0.0, blue: float = 0.0) -> list[tuple]:
    return [("clear_color", red, green, blue, 1.0), ("clear_depth", 1.0),
            ("clear", "COLOR_BUFFER_BIT|DEPTH_BUFFER_BIT")]


@lru_cache(maxsize=1)
def icosphere() -> Mesh:
    """An icosphere of 1,280 triangles with exact normals and (s, t) by longitude and
    latitude."""
    ico = trimesh.creation.icosphere(subdivisions=3)
    unit = ico.vertices / np.linalg.norm(ico.vertices, axis=1, keepdims=True)
    texcoords = np.stack([np.arctan2(unit[:, 0], unit[:, 2]) / (2 * np.pi) + 0.5,
                          np.arccos(np.clip(-unit[:, 1], -1.0, 1.0)) / np.pi], axis=1)
    return Mesh(unit, ico.faces, normals=unit, texcoords=texcoords)


@lru_cache(maxsize=2)
def environment(size: int = 64) -> CubeMap:
    """The lecture's procedural courtyard seen from the origin, as a cube map."""
    return render_cube_map(procedural_environment, (0.0, 0.0, 0.0), size)
