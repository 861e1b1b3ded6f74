"""Procedural meshes shared by the demos and the environment scene.

Plain NumPy (no trimesh), counter-clockwise from the side that faces the default
cameras, with vertex colours for the fixed-function pipeline.
"""

from __future__ import annotations

import numpy as np

from .mesh import Mesh


def checkered_floor(cells: int, half_size: float) -> Mesh:
    """The plane y = 0 as cells x cells quads with alternating vertex colours.

    Parameters
    ----------
    cells : int
        Quads along each side.
    half_size : float
        The square spans ``|x|, |z| <= half_size``.

    Returns
    -------
    Mesh
        Four vertices per quad: positions (4 C, 3), colors (4 C, 3) float64 (grey, the
        dark and light cells alternating), triangles (2 C, 3), C = cells^2; no normals.
    """
    edges = np.linspace(-half_size, half_size, cells + 1)
    x0, z0 = np.meshgrid(edges[:-1], edges[:-1])
    step = edges[1] - edges[0]
    corners = np.array([[0, 0], [0, 1], [1, 1], [1, 0]]) * step             # CCW from above
    xz = np.stack([x0.ravel(), z0.ravel()], axis=1)[:, None, :] + corners    # (C, 4, 2)
    positions = np.zeros((len(xz) * 4, 3))
    positions[:, [0, 2]] = xz.reshape(-1, 2)
    dark = ((np.arange(cells)[:, None] + np.arange(cells)[None, :]) % 2).ravel()
    shade = np.where(dark, 0.35, 0.75)
    colors = np.repeat(np.stack([shade, shade, shade * 0.95], axis=1), 4, axis=0)
    base = np.arange(len(xz))[:, None] * 4
    triangles = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]])
    return Mesh(positions, triangles, colors=colors)


def ground_square(half_size: float) -> Mesh:
    """The square ``|x|, |z| <= half_size`` of the plane y = 0, two triangles counter-clockwise
    seen from above, normals +y.

    Parameters
    ----------
    half_size : float

    Returns
    -------
    Mesh
        positions (4, 3), normals (4, 3) float64, triangles (2, 3).
    """
    h = half_size
    positions = np.array([[-h, 0, -h], [-h, 0, h], [h, 0, h], [h, 0, -h]], dtype=float)
    return Mesh(positions, np.array([[0, 1, 2], [0, 2, 3]]),
                normals=np.tile([0.0, 1.0, 0.0], (4, 1)))


def wall(half_size: float = 1.0, cells: int = 1) -> Mesh:
    """The square ``|x|, |y| <= half_size`` of the plane z = 0 facing +z, cells x cells quads,
    texture coordinates (s, t) from (0, 0) at (-h, -h) to (1, 1) at (h, h), normals +z:
    object space is C8E1v_bumpWall's tangent space (u = +x, v = +y, n = +z).

    Parameters
    ----------
    half_size : float
    cells : int
        Quads along each side.

    Returns
    -------
    Mesh
        positions (V, 3), normals (V, 3), texcoords (V, 2) float64 with
        V = (cells + 1)^2, triangles (2 cells^2, 3).
    """
    st = np.linspace(0.0, 1.0, cells + 1)
    s, t = np.meshgrid(st, st)
    texcoords = np.stack([s.ravel(), t.ravel()], axis=1)
    positions = np.zeros((len(texcoords), 3))
    positions[:, :2] = (texcoords * 2.0 - 1.0) * half_size
    corner = (np.arange(cells)[:, None] * (cells + 1) + np.arange(cells)[None, :]).ravel()
    quads = corner[:, None] + [0, 1, cells + 2, cells + 1]                  # CCW from +z
    triangles = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    return Mesh(positions, triangles, normals=np.tile([0.0, 0.0, 1.0], (len(positions), 1)),
                texcoords=texcoords)


def uv_sphere(radius: float = 1.0, rings: int = 48, segments: int = 96) -> Mesh:
    """A sphere of ``rings`` x ``segments`` quads with exact normals and texture
    coordinates s = longitude / 2 pi (from +z toward +x), t = latitude from the south
    pole (-y, t = 0) to the north pole (t = 1); the seam column is doubled so s runs
    0..1 without a jump.

    Parameters
    ----------
    radius : float
    rings, segments : int
        Quads from pole to pole, and around.

    Returns
    -------
    Mesh
        positions (V, 3), normals (V, 3) (unit), texcoords (V, 2) float64 with
        V = (rings + 1)(segments + 1), triangles (2 rings segments, 3).
    """
    t = np.linspace(0.0, 1.0, rings + 1)
    s = np.linspace(0.0, 1.0, segments + 1)
    ss, tt = np.meshgrid(s, t)
    polar, azimuth = np.pi * (1.0 - tt), 2.0 * np.pi * ss
    normals = np.stack([np.sin(polar) * np.sin(azimuth), np.cos(polar),
                        np.sin(polar) * np.cos(azimuth)], axis=-1).reshape(-1, 3)
    row = segments + 1
    corner = (np.arange(rings)[:, None] * row + np.arange(segments)[None, :]).ravel()
    quads = corner[:, None] + [0, 1, row + 1, row]                  # CCW seen from outside
    triangles = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    texcoords = np.stack([ss.ravel(), tt.ravel()], axis=1)
    return Mesh(normals * radius, triangles, normals=normals, texcoords=texcoords)
