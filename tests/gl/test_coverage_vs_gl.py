"""Coverage and clipping against Mesa's llvmpipe, the same triangles drawn by both.

Vertices go to both as float32 (what the GL vertex buffer holds), so both snap the
same numbers. Each triangle is drawn alone into a 64x64 framebuffer and the two
coverage masks are compared pixel by pixel.
"""

import numpy as np
import pytest

import softpipe as sp

from .twin_helpers import both

SIZE = 64


def random_triangles(count: int, seed: int = 1) -> np.ndarray:
    """(count, 3, 2) window-space vertices: tiny, slivers, huge, on pixel centres, on
    pixel edges, random; both windings (random order)."""
    rng = np.random.default_rng(seed)
    kinds = rng.integers(0, 6, count)
    out = np.empty((count, 3, 2))
    for kind in range(6):
        n = int((kinds == kind).sum())
        if kind == 0:       # tiny: all corners within 1.5 px
            base = rng.uniform(0, SIZE, (n, 1, 2))
            tri = base + rng.uniform(-0.75, 0.75, (n, 3, 2))
        elif kind == 1:     # slivers: a long edge and a third vertex near it
            a, b = rng.uniform(-8, SIZE + 8, (2, n, 2))
            c = a + rng.uniform(0, 1, (n, 1)) * (b - a) + rng.normal(0, 0.3, (n, 2))
            tri = np.stack([a, b, c], axis=1)
        elif kind == 2:     # huge: far outside the viewport
            tri = rng.uniform(-5000, 5000, (n, 3, 2))
        elif kind == 3:     # vertices on pixel centres
            tri = rng.integers(-4, SIZE + 4, (n, 3, 2)) + 0.5
        elif kind == 4:     # vertices on pixel edges and corners
            tri = rng.integers(-4, SIZE + 4, (n, 3, 2)).astype(float)
        else:               # anywhere near the view
            tri = rng.uniform(-16, SIZE + 16, (n, 3, 2))
        out[kinds == kind] = tri
    return out


def window_triangle_mesh(window_xy: np.ndarray) -> sp.Mesh:
    ndc = (window_xy / (SIZE / 2) - 1).astype(np.float32).astype(np.float64)
    return sp.Mesh(np.column_stack([ndc, np.zeros(3)]), [[0, 1, 2]])


def coverage(ctx, mesh) -> np.ndarray:
    ctx.clear(sp.COLOR_BUFFER_BIT)
    ctx.draw(mesh)
    return ctx.read_pixels()[..., 0] > 0


def distance_to_edges(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Distance in pixels from each point to the nearest of the triangle's edge lines."""
    distances = []
    for k in range(3):
        start, direction = corners[k], corners[(k + 1) % 3] - corners[k]
        normal = np.array([-direction[1], direction[0]]) / np.linalg.norm(direction)
        distances.append(np.abs((points - start) @ normal))
    return np.min(distances, axis=0)


def test_coverage_equals_llvmpipe_for_2000_random_triangles():
    triangles = random_triangles(2000)
    ours, theirs = both(SIZE, SIZE)
    differing = covered = 0
    for corners in triangles:
        mesh = window_triangle_mesh(corners)
        a, b = coverage(ours, mesh), coverage(theirs, mesh)
        covered += int(b.sum())
        rows, cols = np.nonzero(a != b)
        if len(rows) == 0:
            continue
        differing += len(rows)
        # Every differing pixel is explained: it belongs to a triangle that crosses the
        # viewport's border, where llvmpipe clips x and y at the border and snaps the
        # new (float32) vertices, which moves the clipped edges by up to half a
        # sub-pixel (1/512 px); softpipe keeps the original edges (a guard band). So
        # the pixel centres that differ lie within 1/512 px of an edge line: on it, for
        # the triangles with vertices on pixel centres or edges.
        window = (mesh.positions[:, :2] + 1) * (SIZE / 2)
        assert (window < 0).any() or (window > SIZE).any()
        centres = np.column_stack([cols + 0.5, SIZE - 1 - rows + 0.5])
        assert distance_to_edges(centres, window).max() < 1 / 512
    total = len(triangles) * SIZE * SIZE
    assert covered > 100_000                      # the set is not trivially empty
    # Measured: 257 differing pixels of 8,192,000 (3.1e-5), all of the kind above.
    assert differing / total <= 1e-4


@pytest.mark.parametrize("scene", ["near_plane", "behind_eye", "huge"])
def test_clipped_triangles_render_like_llvmpipe(scene):
    ours, theirs = both(SIZE, SIZE)
    for ctx in (ours, theirs):
        ctx.matrix_mode(sp.PROJECTION)
        ctx.perspective(70.0, 1.0, 0.5, 100.0)
        ctx.matrix_mode(sp.MODELVIEW)
        ctx.color(1.0, 0.5, 0.25)
    if scene == "near_plane":      # a floor from in front of the eye to behind it
        positions = [[-20, -1, -30], [20, -1, -30], [0, -1, 20]]
    elif scene == "behind_eye":    # one corner behind the eye, two in front
        positions = [[-2, -1, -5], [2, 1, -5], [0.5, 0.2, 3]]
    else:                          # coordinates of 1e7
        positions = [[-1e7, -1e7, -10], [1e7, -1e7, -10], [0, 1e7, -10]]
    mesh = sp.Mesh(np.asarray(positions, dtype=np.float32).astype(float), [[0, 1, 2]])
    for ctx in (ours, theirs):
        ctx.draw(mesh)
    a, b = ours.read_pixels(), theirs.read_pixels()
    assert np.isfinite(ours.read_pixels_float()).all()
    assert (b[..., 3] > 0).sum() > 50
    differing = (a[..., 3] > 0) != (b[..., 3] > 0)
    # Measured: identical coverage in all three scenes. Clipped vertices are computed
    # in float64 here and in float32 by llvmpipe, so a pixel centre within ~1e-4 px of
    # a clipped edge could differ: at most 2 such pixels are allowed.
    assert differing.sum() <= 2
    same = ~differing & (b[..., 3] > 0)
    # Green is 0.5 * 255 = 127.5, a rounding tie: interpolation rounding (float64 here,
    # float32 there) decides between 127 and 128.
    assert np.abs(a[same].astype(int) - b[same]).max() <= 1
