"""Stage 2, primitive assembly and clipping in homogeneous space.

Each triangle is tested against seven half-spaces of clip space (a vertex on a plane is
inside, as in GL's -w <= x, y, z <= w):

    w >= tiny (first: no vertex with w <= 0 is ever divided),
    x and y against a guard band |x|, |y| <= g w, g = 65536 / max(viewport size),
    near  z >= -w,  far  z <= w

The guard band replaces GL's x/y clip planes, as in Mesa's llvmpipe: a triangle only
partly outside the viewport keeps its exact edges and the rasterizer's scissor to the
viewport cuts it, while the band keeps window coordinates within +-32768 pixels of the
viewport centre so the fixed-point edge functions of the setup stage cannot overflow.
Triangles wholly inside are passed through untouched (the common case costs one
parallel pass over the vertices for their outcodes: the same test as NumPy columns
measured 35 ms at 655k vertices, about 1 ms here); those that cross a plane are clipped
by Sutherland-Hodgman in Numba, interpolating every packed varying linearly in clip
space (which is what makes perspective-correct interpolation of the clipped vertices
right), and fanned back into triangles in the original primitive order. Each output
triangle carries the index of the input triangle it came from (``source``), so the
pixel history can name the triangle as the mesh gives it.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

PLANE_COUNT = 7
W_MIN = np.finfo(np.float64).tiny
"""Smallest w a clipped vertex may have: 1 / W_MIN is still a finite float64."""


def guard_band(viewport_width: int, viewport_height: int) -> float:
    """g of the x/y planes |x| <= g w, in NDC units: +-32768 px around the centre."""
    return 65536.0 / max(viewport_width, viewport_height)


def clip_triangles(vertices: np.ndarray, triangles: np.ndarray,
                   guard: float) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Clip triangles against the clip volume.

    Parameters
    ----------
    vertices : (N, 4 + K) float64, clip position then varyings.
    triangles : (T, 3) int64 indices into ``vertices``.

    Returns
    -------
    vertices : (N', 4 + K) float64, every one inside the clip volume: the vertices the
        kept triangles use and the new vertices on the planes.
    triangles : (T', 3) int64 indices into them, in primitive order.
    source : (T',) int64, the index in the input ``triangles`` of each output triangle
        (a clipped triangle fans into several with the same source); None when every
        triangle is wholly inside (the inputs are returned, and source would be
        0..T-1: 10 MiB at 1.3M triangles that only the pixel history reads).
    """
    outcodes = outcodes_of(vertices, guard)
    if not outcodes.any():                                  # the common case: all inside
        return vertices, triangles, None
    corner_codes = outcodes[triangles]                                     # (T, 3)
    rejected = (corner_codes[:, 0] & corner_codes[:, 1] & corner_codes[:, 2]) != 0
    crossing = ((corner_codes[:, 0] | corner_codes[:, 1] | corner_codes[:, 2]) != 0) & ~rejected
    if not crossing.any():
        kept = np.flatnonzero(~rejected)
        return (*_referenced(vertices, triangles[kept]), kept)
    status = np.where(rejected, 0, np.where(crossing, 2, 1)).astype(np.int8)
    new_vertices, new_count, out_triangles, out_source, tri_count = _clip_kernel(
        vertices, triangles, status, guard)
    return (*_referenced(np.concatenate([vertices, new_vertices[:new_count]]),
                         out_triangles[:tri_count]), out_source[:tri_count])


def _referenced(vertices: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Only the vertices some triangle uses, re-indexed: the vertices clipping dropped
    (behind the eye, w <= 0) must not reach the setup stage's division by w."""
    used = np.zeros(len(vertices), dtype=bool)
    used[triangles.ravel()] = True
    new_index = np.cumsum(used) - 1
    return vertices[used], new_index[triangles]


@njit(cache=True)
def plane_distance(vertex: np.ndarray, plane: int, guard: float) -> float:
    """Signed distance of a clip position (x, y, z, w, ...) to plane 0..6 of the module
    docstring, in that order; >= 0 is inside."""
    x, y, z, w = vertex[0], vertex[1], vertex[2], vertex[3]
    if plane == 0:
        return w - W_MIN
    if plane == 1:
        return guard * w + x
    if plane == 2:
        return guard * w - x
    if plane == 3:
        return guard * w + y
    if plane == 4:
        return guard * w - y
    if plane == 5:
        return w + z
    return w - z


@njit(cache=True, parallel=True)
def outcodes_of(vertices, guard):
    """(N,) uint8 outcodes: bit p set where the vertex is outside plane p."""
    codes = np.zeros(vertices.shape[0], dtype=np.uint8)
    for k in prange(vertices.shape[0]):
        code = 0
        for plane in range(PLANE_COUNT):
            if plane_distance(vertices[k], plane, guard) < 0.0:
                code |= 1 << plane
        codes[k] = code
    return codes


@njit(cache=True)
def _clip_kernel(vertices, triangles, status, guard):
    """Sutherland-Hodgman for the triangles with status 2; status 1 passes, 0 is dropped.

    An intersection is always computed from the inside vertex towards the outside one,
    so two triangles sharing a clipped edge get bit-identical new vertices. The plane
    w >= W_MIN comes first, so the later planes only ever see w > 0. A convex
    polygon meets a plane at most twice and gains at most one vertex per plane; the caps
    below hold that bound even for a polygon that rounding made slightly non-convex, so
    no write can leave the buffers.
    """
    n, width = vertices.shape
    crossing = 0
    for s in status:
        crossing += s == 2
    max_vertices = 3 + PLANE_COUNT
    new_vertices = np.empty((crossing * PLANE_COUNT * 2, width))
    out = np.empty((len(triangles) + crossing * (max_vertices - 3), 3), dtype=np.int64)
    out_source = np.empty(len(out), dtype=np.int64)
    polygon = np.empty(max_vertices, dtype=np.int64)
    clipped = np.empty(max_vertices, dtype=np.int64)
    new_count = 0
    tri_count = 0
    for t in range(len(triangles)):
        if status[t] == 1:
            out[tri_count] = triangles[t]
            out_source[tri_count] = t
            tri_count += 1
            continue
        if status[t] == 0:
            continue
        count = 3
        for k in range(3):
            polygon[k] = triangles[t, k]
        for plane in range(PLANE_COUNT):
            kept = 0
            crossings = 0
            for k in range(count):
                a = polygon[k]
                b = polygon[(k + 1) % count]
                va = vertices[a] if a < n else new_vertices[a - n]
                vb = vertices[b] if b < n else new_vertices[b - n]
                da = plane_distance(va, plane, guard)
                db = plane_distance(vb, plane, guard)
                if da >= 0.0 and kept < max_vertices:
                    clipped[kept] = a
                    kept += 1
                if (da >= 0.0) != (db >= 0.0) and crossings < 2 and kept < max_vertices:
                    crossings += 1
                    if da >= 0.0:
                        inside, outside, d_in, d_out = va, vb, da, db
                    else:
                        inside, outside, d_in, d_out = vb, va, db, da
                    s = d_in / (d_in - d_out)
                    for j in range(width):
                        new_vertices[new_count, j] = inside[j] + s * (outside[j] - inside[j])
                    # Rounding can put a point meant for w = W_MIN at w = 0: keep 1/w finite.
                    new_vertices[new_count, 3] = max(new_vertices[new_count, 3], W_MIN)
                    clipped[kept] = n + new_count
                    kept += 1
                    new_count += 1
            count = kept
            for k in range(count):
                polygon[k] = clipped[k]
            if count < 3:
                break
        for k in range(1, count - 1):
            out[tri_count, 0] = polygon[0]
            out[tri_count, 1] = polygon[k]
            out[tri_count, 2] = polygon[k + 1]
            out_source[tri_count] = t
            tri_count += 1
    return new_vertices, new_count, out, out_source, tri_count
