"""The procedural environment: a courtyard under a sky, drawn by the pipeline, so that
environment maps need no download.

The lecture's environment-mapping algorithm (section 1, "Környezet leképezés") starts
with "produce and load a 2D image of the environment"; its cube-map slide adds that any
renderer can produce one in real time. :func:`procedural_environment` is such a scene
for :func:`softpipe.lecture.render_cube_map`: every direction looks different, so a face
in the wrong place, a mirrored face or a sky that is not up shows at a glance.
"""

from __future__ import annotations

import functools

import numpy as np

from .. import constants as gl
from ..context import Context
from ..mesh import Mesh
from ..shapes import checkered_floor

SUN_DIRECTION = np.array([0.45, 0.6, -0.66]) / np.linalg.norm([0.45, 0.6, -0.66])
"""Where the procedural environment's sun is: (3,) float64, world space, unit length."""

WALL_COLORS = {"+x": (0.85, 0.25, 0.2), "-x": (0.2, 0.8, 0.85),
               "+z": (0.3, 0.8, 0.3), "-z": (0.9, 0.8, 0.2)}
"""Base colours of the four walls of the procedural environment, by the axis they face."""

_HALF_WIDTH = 8.0           # the courtyard's walls stand at x, z = +-8
_GROUND_Y, _WALL_TOP = -1.0, 2.5
_SKY_RADIUS, _SUN_DISTANCE, _SUN_RADIUS = 40.0, 30.0, 2.5


def procedural_environment(ctx: Context) -> None:
    """A scene callback for ``render_cube_map``: a courtyard under a sky, drawn
    fixed-function with vertex colours (lighting off).

    World space, y up: the ground y = -1 is a checkered grid of 1-unit cells inside four
    walls at x, z = +-8 (tops at y = 2.5, about 24 degrees above the horizon from the
    origin), coloured +X red, -X cyan, +Z green, -Z yellow. Each wall brightens from its
    left end to its right end as seen from the origin, so a mirrored face is visible; the
    sky is a dome of radius 40 from a pale horizon to a deep blue zenith, with a sun disk
    toward ``SUN_DIRECTION``. Nothing is coplanar, so no pixel depends on a depth tie.

    It clears colour and depth, enables the depth test and leaves the projection alone;
    it draws with the modelview it is given (the camera), pushing and popping it.
    """
    ctx.clear_color(0.0, 0.0, 0.0, 1.0)
    ctx.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT)
    ctx.enable(gl.DEPTH_TEST)
    ctx.disable(gl.LIGHTING)
    ctx.matrix_mode(gl.MODELVIEW)
    meshes = _environment_meshes()
    for mesh in meshes[:-1]:
        ctx.draw(mesh)
    ctx.push_matrix()
    ctx.translate(0.0, _GROUND_Y, 0.0)
    ctx.draw(meshes[-1])
    ctx.pop_matrix()


@functools.lru_cache(maxsize=1)
def _environment_meshes() -> tuple[Mesh, ...]:
    """Sky, sun, the four walls and (last, at y = 0) the ground grid, built once."""
    return (_sky_dome(), _sun_disk(), *(_wall(axis) for axis in WALL_COLORS),
            checkered_floor(int(2 * _HALF_WIDTH), _HALF_WIDTH))


def _sky_dome() -> Mesh:
    """An icosphere of radius 40 coloured by elevation (below the horizon: dark grey)."""
    import trimesh  # here, not at import: it takes ~0.5 s
    sphere = trimesh.creation.icosphere(subdivisions=4)
    up = sphere.vertices[:, 1]
    horizon, zenith = np.array([0.85, 0.9, 1.0]), np.array([0.15, 0.35, 0.85])
    mix = np.clip(up, 0.0, 1.0)[:, None] ** 0.6
    colors = horizon * (1.0 - mix) + zenith * mix
    colors[up < 0.0] = (0.25, 0.25, 0.25)
    return Mesh(sphere.vertices * _SKY_RADIUS, sphere.faces, colors=colors)


def _sun_disk(segments: int = 32) -> Mesh:
    """A disk facing the origin at distance 30 toward SUN_DIRECTION: a triangle fan."""
    axis = SUN_DIRECTION
    side = np.cross(axis, (0.0, 1.0, 0.0))
    side /= np.linalg.norm(side)
    other = np.cross(side, axis)
    angles = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    rim = (np.cos(angles)[:, None] * side + np.sin(angles)[:, None] * other) * _SUN_RADIUS
    positions = np.vstack([np.zeros(3), rim]) + axis * _SUN_DISTANCE
    colors = np.vstack([(1.0, 1.0, 0.85), np.tile((1.0, 0.85, 0.4), (segments, 1))])
    ring = np.arange(segments)
    triangles = np.stack([np.zeros(segments, int), 1 + ring, 1 + (ring + 1) % segments], axis=1)
    return Mesh(positions, triangles, colors=colors)


def _wall(axis: str, columns: int = 8, rows: int = 3) -> Mesh:
    """The wall facing the centre from the ``axis`` side, as a grid of quads whose
    colour brightens from its left end to its right end seen from the origin and
    darkens toward the ground."""
    sign = 1.0 if axis[0] == "+" else -1.0
    normal = np.zeros(3)
    normal["xyz".index(axis[1])] = sign
    right = np.cross(normal, (0.0, 1.0, 0.0))          # rightward seen from the origin
    a, h = (grid.ravel() for grid in np.meshgrid(np.linspace(0.0, 1.0, columns + 1),
                                                 np.linspace(0.0, 1.0, rows + 1)))
    positions = (normal * _HALF_WIDTH + np.outer(2.0 * a - 1.0, right) * _HALF_WIDTH
                 + np.outer(_GROUND_Y + h * (_WALL_TOP - _GROUND_Y), (0.0, 1.0, 0.0)))
    shade = (0.45 + 0.55 * a) * (0.7 + 0.3 * h)
    colors = np.outer(shade, WALL_COLORS[axis])
    corner = (np.arange(rows)[:, None] * (columns + 1) + np.arange(columns)[None, :]).ravel()
    quads = np.stack([corner, corner + 1, corner + columns + 2, corner + columns + 1], axis=1)
    triangles = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    return Mesh(positions, triangles, colors=colors)
