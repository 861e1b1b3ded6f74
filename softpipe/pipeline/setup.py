"""Stage 3, triangle setup: parallel Numba loops, one vertex and then one triangle per
iteration (as a GPU's setup unit works).

1. Viewport transform (GL 2.1 section 2.11.1): x_w = (x_ndc + 1) w/2 + x, likewise y,
   z_w = ((f - n) z_ndc + n + f) / 2.
2. Snapping: window x, y are rounded to 1/256 pixel (8 sub-pixel bits, as llvmpipe),
   so every edge test below is exact integer arithmetic: shared edges are watertight.
3. Facing from the sign of the snapped signed area (GL 2.1 eq. 3.6) with ``front_face``;
   culling; zero-area triangles are dropped (they cover no pixel centre).
4. Edge functions E_k(p) = A_k p_x + B_k p_y + C_k for the edge opposite vertex k, with
   the vertices ordered counter-clockwise so E_k >= 0 inside. A pixel centre exactly on
   an edge belongs to the triangle only if the edge is a *left* or a *bottom* edge
   (:data:`TIE_RULE`), so two triangles sharing the edge produce it exactly once.
5. Pixel bounding boxes (of the pixels whose centres, or with multisampling whose
   samples, lie in the corners' box) cut to the viewport, the framebuffer and the scissor box;
   the barycentric planes (from the unsnapped corners), polygon offset, and 1/w and the
   varyings per corner for perspective-correct interpolation.

The steps run in Numba loops over both cores: per vertex (:func:`_window_coordinates`),
then per triangle which ones survive (:func:`_survivors`) and the arrays of those only
(:func:`_kept_triangles`), so no temporary the size of all triangles is made. The same
steps as vectorized NumPy measured 107 ms at 1.3M triangles (17 ms here) and made
temporaries for every triangle; the results are bit for bit the same (the same float64
operations in the same order, no fast-math).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numba import njit, prange

from .. import constants as gl

if TYPE_CHECKING:
    from ..state import Rasterization
    from .draw import DrawState

SUBPIXEL_BITS = 8
SUBPIXEL = 1 << SUBPIXEL_BITS
TIE_RULE = "bottom-left"
"""Which edges own the pixel centres on them, in GL's window coordinates (y up): a
*left* edge has the interior to its right, a *bottom* edge is horizontal with the
interior above. GL only requires some such rule; this is what Mesa's llvmpipe does for
a framebuffer object, measured (tests/gl/test_coverage_vs_gl.py). It is D3D's "top-left"
rule seen in a y-down image, i.e. with the rows of ``read_pixels``."""

PIXEL_CENTRE = ((SUBPIXEL // 2,), (SUBPIXEL // 2,))
"""The x and y offsets (1/256 pixel) of the one sample of a pixel without multisampling."""

MAX_VERTICES = 2**31 - 1
"""Most vertices one draw may have after clipping: the corners are stored as int32 (an
(N, 4) float64 array of that many vertices alone would take 64 GiB)."""


@dataclass(frozen=True)
class SetupTriangles:
    """What the fragment loop reads: T triangles over N vertices with K varyings.

    corners : (T, 3) int32 vertex indices, counter-clockwise in window space.
    edges : (T, 3, 3) int64, A, B, C of each edge function in 1/256-pixel units.
    bias : (T, 3) int8, the smallest E_k that is inside: 0 on owned edges, else 1.
    bbox : (T, 4) int32, pixel rectangle x0, y0, x1, y1 (inclusive), inside the bounds.
    plane : (T, 6) float64, x0, y0 and the x and y slopes of b1 and b2: the barycentrics
        at a point are b1 = s1x (x - x0) + s1y (y - y0), likewise b2, b0 = 1 - b1 - b2.
    depth_offset : (T,) float64, glPolygonOffset's offset (zeros when disabled).
    depth, inv_w : (N,) float64, window z and 1 / w_clip per vertex.
    varyings : (N, K) float64 per vertex.
    primitive : (T,) int64, each triangle's index in the triangles given to the setup
        (culling and empty triangles leave gaps), for the pixel history.
    """

    corners: np.ndarray
    edges: np.ndarray
    bias: np.ndarray
    bbox: np.ndarray
    plane: np.ndarray
    depth_offset: np.ndarray
    depth: np.ndarray
    inv_w: np.ndarray
    varyings: np.ndarray
    primitive: np.ndarray

    def __len__(self) -> int:
        return len(self.bbox)


def setup_triangles(vertices: np.ndarray, triangles: np.ndarray, state: DrawState,
                    samples: tuple[tuple[int, ...], tuple[int, ...]] = PIXEL_CENTRE
                    ) -> SetupTriangles:
    """Window-space setup of clipped triangles (see the module docstring for the steps).

    Parameters
    ----------
    vertices : (N, 4 + K) float64
        Clip positions (w > 0 after clipping) and K varying components per vertex.
    triangles : (T, 3) int64
        Vertex indices of the clipped triangles.
    state : DrawState
        The draw's viewport, depth range, culling, polygon offset and write bounds.
    samples : (x offsets, y offsets)
        Where a pixel's samples lie, in 1/256 pixel (:func:`softpipe.pipeline.samples.
        sample_offsets`); the default is one sample at the centre.

    Notes
    -----
    Window coordinates, depth and 1/w are computed once per vertex; per-triangle arrays
    are built only for the triangles that survive culling and have a sample inside
    their box. The
    arrays are allocated here and filled by the Numba loops (so that NumPy, and a memory
    trace, sees every one of them).
    """
    raster = state.raster
    n = len(vertices)
    if n > MAX_VERTICES:
        raise ValueError(f"vertices: at most {MAX_VERTICES} per draw, got {n}")
    inv_w, wx, wy, depth = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    fx, fy = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    _window_coordinates(vertices, raster.viewport, raster.depth_range,
                        inv_w, wx, wy, fx, fy, depth)
    keep = np.empty(len(triangles), dtype=bool)
    extent = (min(samples[0]), max(samples[0]), min(samples[1]), max(samples[1]))
    _survivors(fx, fy, triangles, raster.front_face == gl.CCW, *_kept_sides(raster),
               state.bounds, extent, keep)
    kept = np.flatnonzero(keep)
    count = len(kept)
    corners = np.empty((count, 3), dtype=np.int32)
    edges = np.empty((count, 3, 3), dtype=np.int64)
    bias = np.empty((count, 3), dtype=np.int8)
    bbox = np.empty((count, 4), dtype=np.int32)
    plane = np.empty((count, 6))
    _kept_triangles(fx, fy, wx, wy, triangles, kept, state.bounds, extent,
                    corners, edges, bias, bbox, plane)
    if raster.polygon_offset_fill:
        offset = polygon_offset(plane, depth[corners], raster.polygon_offset_factor,
                                raster.polygon_offset_units)
    else:
        offset = np.zeros(len(kept))

    return SetupTriangles(
        corners=corners, edges=edges, bias=bias, bbox=bbox, plane=plane,
        depth_offset=offset, depth=depth, inv_w=inv_w, varyings=vertices[:, 4:],
        primitive=kept,
    )


@njit(cache=True, parallel=True, error_model="numpy")
def _window_coordinates(vertices, viewport, depth_range, inv_w, wx, wy, fx, fy, depth):
    """Per vertex (steps 1-2), into the (N,) arrays given: 1/w, window x and y, x and y
    snapped to 1/256 pixel (int64, round half to even) and window depth."""
    vx, vy, vw, vh = viewport
    near, far = depth_range
    for k in prange(vertices.shape[0]):
        inv_w[k] = 1.0 / vertices[k, 3]                           # w > 0 after clipping
        wx[k] = (vertices[k, 0] * inv_w[k] + 1.0) * (vw / 2.0) + vx
        wy[k] = (vertices[k, 1] * inv_w[k] + 1.0) * (vh / 2.0) + vy
        fx[k] = np.int64(np.rint(wx[k] * SUBPIXEL))
        fy[k] = np.int64(np.rint(wy[k] * SUBPIXEL))
        depth[k] = ((far - near) * vertices[k, 2] * inv_w[k] + (near + far)) / 2.0


def _kept_sides(raster: Rasterization) -> tuple[bool, bool]:
    """(front faces are drawn, back faces are drawn) under glCullFace."""
    if not raster.cull_face_enabled:
        return True, True
    return (raster.cull_face not in (gl.FRONT, gl.FRONT_AND_BACK),
            raster.cull_face not in (gl.BACK, gl.FRONT_AND_BACK))


@njit(cache=True, error_model="numpy")
def snapped_area(fx, fy, k0, k1, k2):
    """Twice the signed area of the snapped triangle (k0, k1, k2), in 1/256-pixel units
    squared (GL 2.1 eq. 3.6; > 0 counter-clockwise). Exact: int64."""
    x0, x1, x2 = fx[k0], fx[k1], fx[k2]
    y0, y1, y2 = fy[k0], fy[k1], fy[k2]
    return (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)


@njit(cache=True, error_model="numpy")
def pixel_box(fx, fy, k0, k1, k2, bounds, extent):
    """(x0, y0, x1, y1), inclusive: the pixels with a sample in the snapped corners'
    bounding box, cut to ``bounds`` (x1, y1 exclusive there); empty (x0 > x1 or y0 > y1)
    when none has. ``extent`` = (lo_x, hi_x, lo_y, hi_y) bounds the samples' offsets in a
    pixel (1/256 px; 128 for all four with one sample, the centre): pixel i has a sample
    in [min, max] when i * 256 + hi >= min and i * 256 + lo <= max."""
    lo_x, hi_x, lo_y, hi_y = extent
    bx0, by0, bx1, by1 = bounds
    x0 = max(-((hi_x - min(fx[k0], fx[k1], fx[k2])) // SUBPIXEL), bx0)
    y0 = max(-((hi_y - min(fy[k0], fy[k1], fy[k2])) // SUBPIXEL), by0)
    x1 = min((max(fx[k0], fx[k1], fx[k2]) - lo_x) // SUBPIXEL, bx1 - 1)
    y1 = min((max(fy[k0], fy[k1], fy[k2]) - lo_y) // SUBPIXEL, by1 - 1)
    return x0, y0, x1, y1


@njit(cache=True, parallel=True, error_model="numpy")
def _survivors(fx, fy, triangles, ccw_is_front, keep_front, keep_back, bounds, extent,
               keep):
    """Per triangle, into the (T,) bool ``keep``: does it survive culling and have a
    sample (``extent``, see :func:`pixel_box`) inside ``bounds`` in its box?"""
    for t in prange(triangles.shape[0]):
        k0, k1, k2 = triangles[t, 0], triangles[t, 1], triangles[t, 2]
        area = snapped_area(fx, fy, k0, k1, k2)
        front = area > 0 if ccw_is_front else area < 0
        x0, y0, x1, y1 = pixel_box(fx, fy, k0, k1, k2, bounds, extent)
        keep[t] = (area != 0 and (keep_front if front else keep_back)
                   and x0 <= x1 and y0 <= y1)


@njit(cache=True, error_model="numpy")
def edge_function(xa, ya, xb, yb):
    """(A, B, C, bias) of the edge from a to b, E(p) = A p_x + B p_y + C >= 0 on its
    left (the interior of a counter-clockwise triangle); bias 0 when the edge owns the
    centres on it (a left edge, dy < 0, or a bottom edge, dy = 0 and dx > 0), else 1."""
    dx, dy = xb - xa, yb - ya
    owned = dy < 0 or (dy == 0 and dx > 0)
    return -dy, dx, dy * xa - dx * ya, 0 if owned else 1


@njit(cache=True, error_model="numpy")
def interpolation_plane(wx0, wy0, wx1, wy1, wx2, wy2, cx, cy, area):
    """The plane (x0, y0, db1/dx, db1/dy, db2/dx, db2/dy) of the barycentrics b1, b2
    over window space, from the *unsnapped* corners as llvmpipe computes its attribute
    planes: depth and varyings then follow the exact triangle, not the one moved by up
    to 1/512 px by snapping.

    p - v0 = b1 (v1 - v0) + b2 (v2 - v0) gives b1 = ((x - x0)(y2 - y0) - (y - y0)(x2 - x0)) / A,
    b2 = ((y - y0)(x1 - x0) - (x - x0)(y1 - y0)) / A, A = twice the signed area.
    A triangle that snapping changed a lot (unsnapped area of the other sign, or less than
    half the snapped ``area``: slivers) uses its snapped corners ``cx``, ``cy``, whose
    planes stay bounded.
    """
    scale = 1.0 / SUBPIXEL
    ex1, ey1 = wx1 - wx0, wy1 - wy0
    ex2, ey2 = wx2 - wx0, wy2 - wy0
    area_f = ex1 * ey2 - ex2 * ey1
    if area_f < (0.5 * scale * scale) * area:
        wx0, wy0 = cx[0] * scale, cy[0] * scale
        ex1, ey1 = cx[1] * scale - wx0, cy[1] * scale - wy0
        ex2, ey2 = cx[2] * scale - wx0, cy[2] * scale - wy0
        area_f = ex1 * ey2 - ex2 * ey1
    inv = 1.0 / area_f
    return wx0, wy0, ey2 * inv, -ex2 * inv, -ey1 * inv, ex1 * inv


@njit(cache=True, parallel=True, error_model="numpy")
def _kept_triangles(fx, fy, wx, wy, triangles, kept, bounds, extent, corners, edges, bias,
                    bbox, plane):
    """The loop's arrays (:class:`SetupTriangles`) of the ``kept`` triangles, into those
    given (area and box computed again from the snapped corners, cheaper than keeping
    them for every triangle): corners in counter-clockwise order (corners 1 and 2 of a clockwise one
    swapped), edge k from corner k+1 to corner k+2 (opposite corner k), bias, box and
    plane."""
    for i in prange(kept.shape[0]):
        t = kept[i]
        k0, k1, k2 = triangles[t, 0], triangles[t, 1], triangles[t, 2]
        area = snapped_area(fx, fy, k0, k1, k2)
        if area < 0:
            k1, k2 = k2, k1
            area = -area
        corners[i, 0], corners[i, 1], corners[i, 2] = k0, k1, k2
        bbox[i, 0], bbox[i, 1], bbox[i, 2], bbox[i, 3] = pixel_box(fx, fy, k0, k1, k2, bounds,
                                                                      extent)
        cx = (fx[k0], fx[k1], fx[k2])
        cy = (fy[k0], fy[k1], fy[k2])
        for k, (a, b) in enumerate(((1, 2), (2, 0), (0, 1))):
            edges[i, k, 0], edges[i, k, 1], edges[i, k, 2], bias[i, k] = edge_function(
                cx[a], cy[a], cx[b], cy[b])
        (plane[i, 0], plane[i, 1], plane[i, 2], plane[i, 3], plane[i, 4],
         plane[i, 5]) = interpolation_plane(wx[k0], wy[k0], wx[k1], wy[k1], wx[k2], wy[k2],
                                            cx, cy, area)


def polygon_offset(plane: np.ndarray, depth: np.ndarray, factor: float, units: float) -> np.ndarray:
    """glPolygonOffset: o = m factor + r units (GL 4.6 section 14.6.5), per triangle of
    corner depths ``depth`` (T, 3).

    m = max(|dz/dx|, |dz/dy|), the depth slopes in window pixels; softpipe's depth buffer
    is floating point, for which r = 2^(e - 23), e the exponent of the triangle's largest
    depth (|z| = f 2^e, 1 <= f < 2).
    """
    dz1, dz2 = depth[:, 1] - depth[:, 0], depth[:, 2] - depth[:, 0]
    dzdx = dz1 * plane[:, 2] + dz2 * plane[:, 4]
    dzdy = dz1 * plane[:, 3] + dz2 * plane[:, 5]
    exponent = np.frexp(np.abs(depth).max(axis=1))[1] - 1          # frexp: f in [0.5, 1)
    return factor * np.maximum(np.abs(dzdx), np.abs(dzdy)) + units * np.exp2(exponent - 23.0)
