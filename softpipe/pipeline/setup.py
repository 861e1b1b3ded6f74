"""Stage 3, triangle setup (vectorized NumPy over all triangles).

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
5. Pixel bounding boxes cut to the viewport, the framebuffer and the scissor box;
   the barycentric planes (from the unsnapped corners), polygon offset, and 1/w and the
   varyings per corner for perspective-correct interpolation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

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


@dataclass(frozen=True)
class SetupTriangles:
    """What the fragment loop reads: T triangles over N vertices with K varyings.

    corners : (T, 3) int64 vertex indices, counter-clockwise in window space.
    edges : (T, 3, 3) int64, A, B, C of each edge function in 1/256-pixel units.
    bias : (T, 3) int64, the smallest E_k that is inside: 0 on owned edges, else 1.
    bbox : (T, 4) int64, pixel rectangle x0, y0, x1, y1 (inclusive), inside the bounds.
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


def setup_triangles(vertices: np.ndarray, triangles: np.ndarray,
                    state: DrawState) -> SetupTriangles:
    """Window-space setup of clipped triangles (see the module docstring for the steps).

    Parameters
    ----------
    vertices : (N, 4 + K) float64
        Clip positions (w > 0 after clipping) and K varying components per vertex.
    triangles : (T, 3) int64
        Vertex indices of the clipped triangles.
    state : DrawState
        The draw's viewport, depth range, culling, polygon offset and write bounds.

    Window coordinates, depth and 1/w are computed once per vertex; per-triangle arrays
    are built only for the triangles that survive culling and have a pixel centre.
    """
    raster = state.raster
    vx, vy, vw, vh = raster.viewport
    inv_w = 1.0 / vertices[:, 3]                                   # w > 0 after clipping
    wx = (vertices[:, 0] * inv_w + 1.0) * (vw / 2.0) + vx
    wy = (vertices[:, 1] * inv_w + 1.0) * (vh / 2.0) + vy
    fx = np.rint(wx * SUBPIXEL).astype(np.int64)
    fy = np.rint(wy * SUBPIXEL).astype(np.int64)

    kept, bbox, area = _survivors(fx, fy, triangles, raster, state.bounds)

    # Order every kept triangle counter-clockwise: swap corners 1 and 2 of clockwise ones.
    corners = triangles[kept]
    clockwise = area < 0
    corners[clockwise, 1], corners[clockwise, 2] = corners[clockwise, 2], corners[clockwise, 1]
    area = np.abs(area)
    cx, cy = fx[corners], fy[corners]                              # (T, 3) snapped corners

    # Edge k runs from corner k+1 to corner k+2, the edge opposite corner k.
    edges = np.empty((len(kept), 3, 3), dtype=np.int64)
    owned = np.empty((len(kept), 3), dtype=bool)
    for k in range(3):
        a, b = (k + 1) % 3, (k + 2) % 3
        dx, dy = cx[:, b] - cx[:, a], cy[:, b] - cy[:, a]
        edges[:, k, 0], edges[:, k, 1] = -dy, dx
        edges[:, k, 2] = dy * cx[:, a] - dx * cy[:, a]
        owned[:, k] = (dy < 0) | ((dy == 0) & (dx > 0))           # left or bottom edge

    plane = interpolation_planes(wx[corners], wy[corners], cx, cy, area)
    near, far = raster.depth_range
    depth = ((far - near) * vertices[:, 2] * inv_w + (near + far)) / 2.0
    if raster.polygon_offset_fill:
        offset = polygon_offset(plane, depth[corners], raster.polygon_offset_factor,
                                raster.polygon_offset_units)
    else:
        offset = np.zeros(len(kept))

    return SetupTriangles(
        corners=corners, edges=edges, bias=(~owned).astype(np.int64), bbox=bbox,
        plane=plane, depth_offset=offset, depth=depth, inv_w=inv_w,
        varyings=vertices[:, 4:], primitive=kept,
    )


def _survivors(fx: np.ndarray, fy: np.ndarray, triangles: np.ndarray, raster: Rasterization,
               bounds: tuple[int, int, int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The triangles that survive culling and hold a pixel centre inside ``bounds``:
    their indices, (K, 4) bounding boxes of pixel centres (x0, y0, x1, y1) and signed
    snapped areas. Its own function so that its per-triangle temporaries (T of them,
    before culling) are freed before the kept triangles' arrays are built (measured at
    1.3M triangles: 76 MiB less at the peak)."""
    i0, i1, i2 = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    x0, x1, x2 = fx[i0], fx[i1], fx[i2]
    y0, y1, y2 = fy[i0], fy[i1], fy[i2]
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    front = area > 0 if raster.front_face == gl.CCW else area < 0
    keep = area != 0
    if raster.cull_face_enabled:
        if raster.cull_face in (gl.FRONT, gl.FRONT_AND_BACK):
            keep &= ~front
        if raster.cull_face in (gl.BACK, gl.FRONT_AND_BACK):
            keep &= front

    half = SUBPIXEL // 2
    bx0, by0, bx1, by1 = bounds
    box_x0 = np.maximum(-((half - np.minimum(np.minimum(x0, x1), x2)) // SUBPIXEL), bx0)
    box_y0 = np.maximum(-((half - np.minimum(np.minimum(y0, y1), y2)) // SUBPIXEL), by0)
    box_x1 = np.minimum((np.maximum(np.maximum(x0, x1), x2) - half) // SUBPIXEL, bx1 - 1)
    box_y1 = np.minimum((np.maximum(np.maximum(y0, y1), y2) - half) // SUBPIXEL, by1 - 1)
    keep &= (box_x0 <= box_x1) & (box_y0 <= box_y1)   # a pixel centre inside the bounds
    kept = np.flatnonzero(keep)
    bbox = np.stack([box_x0[kept], box_y0[kept], box_x1[kept], box_y1[kept]], axis=1)
    return kept, bbox, area[kept]


def interpolation_planes(wx: np.ndarray, wy: np.ndarray, cx: np.ndarray, cy: np.ndarray,
                         snapped_area: np.ndarray) -> np.ndarray:
    """(T, 6) planes of the barycentrics b1, b2 over window space, from the *unsnapped*
    corners (T, 3) as llvmpipe computes its attribute planes: depth and varyings then
    follow the exact triangle, not the one moved by up to 1/512 px by snapping.

    p - v0 = b1 (v1 - v0) + b2 (v2 - v0) gives b1 = ((x - x0)(y2 - y0) - (y - y0)(x2 - x0)) / A,
    b2 = ((y - y0)(x1 - x0) - (x - x0)(y1 - y0)) / A, A = twice the signed area.
    A triangle that snapping changed a lot (unsnapped area of the other sign, or less than
    half the snapped one: slivers) uses its snapped corners, whose planes stay bounded.
    """
    scale = 1.0 / SUBPIXEL
    ex1, ey1 = wx[:, 1] - wx[:, 0], wy[:, 1] - wy[:, 0]
    ex2, ey2 = wx[:, 2] - wx[:, 0], wy[:, 2] - wy[:, 0]
    area_f = ex1 * ey2 - ex2 * ey1
    unstable = area_f < (0.5 * scale * scale) * snapped_area
    if unstable.any():
        wx = np.where(unstable[:, None], cx * scale, wx)
        wy = np.where(unstable[:, None], cy * scale, wy)
        ex1, ey1 = wx[:, 1] - wx[:, 0], wy[:, 1] - wy[:, 0]
        ex2, ey2 = wx[:, 2] - wx[:, 0], wy[:, 2] - wy[:, 0]
        area_f = ex1 * ey2 - ex2 * ey1
    inv = 1.0 / area_f
    plane = np.empty((len(wx), 6))
    plane[:, 0], plane[:, 1] = wx[:, 0], wy[:, 0]
    plane[:, 2], plane[:, 3] = ey2 * inv, -ex2 * inv
    plane[:, 4], plane[:, 5] = -ey1 * inv, ex1 * inv
    return plane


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
