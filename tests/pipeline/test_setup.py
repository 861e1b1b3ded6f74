"""The setup stage's arrays against the GL rules, checked triangle by triangle in plain
Python integers and fractions, and the same for any thread count."""

import math
from fractions import Fraction

import numba
import numpy as np
import pytest

from softpipe import constants as gl
from softpipe.pipeline.draw import draw_state
from softpipe.pipeline.setup import SUBPIXEL, setup_triangles
from softpipe.state import FragmentOps, Rasterization

WIDTH, HEIGHT = 96, 64


def _vertices(rng, n):
    """Clip positions over and beyond a 96x64 viewport, w in [0.5, 2], two varyings; a
    third of them nearly on one line (slivers)."""
    w = rng.uniform(0.5, 2.0, n)
    v = np.empty((n, 6))
    v[:, 0], v[:, 1] = rng.uniform(-1.3, 1.3, n) * w, rng.uniform(-1.3, 1.3, n) * w
    v[: n // 3, 1] = 0.3 * v[: n // 3, 0] + rng.normal(0.0, 1e-3, n // 3) * w[: n // 3]
    v[:, 2], v[:, 3], v[:, 4:] = rng.uniform(-1.0, 1.0, n) * w, w, rng.random((n, 2))
    return v


def _state(cull, front_face, cull_face):
    raster = Rasterization(cull_face_enabled=cull, cull_face=cull_face,
                           front_face=front_face, viewport=(0, 0, WIDTH, HEIGHT))
    ops = FragmentOps(scissor_test=True, scissor=(5, 3, 80, 50))
    return draw_state(ops, raster, WIDTH, HEIGHT)


def _snapped(v):
    """Window position of a clip vertex snapped to 1/256 pixel, as Python integers."""
    x = (v[0] / v[3] + 1.0) * (WIDTH / 2.0)
    y = (v[1] / v[3] + 1.0) * (HEIGHT / 2.0)
    return round(x * SUBPIXEL), round(y * SUBPIXEL)


CASES = [(False, gl.CCW, gl.BACK), (True, gl.CCW, gl.BACK), (True, gl.CW, gl.BACK),
         (True, gl.CCW, gl.FRONT), (True, gl.CCW, gl.FRONT_AND_BACK)]


@pytest.mark.parametrize("cull, front_face, cull_face", CASES)
def test_setup_follows_the_gl_rules_triangle_by_triangle(cull, front_face, cull_face):
    rng = np.random.default_rng(11)
    vertices = _vertices(rng, 300)
    triangles = rng.integers(0, 300, (2000, 3))
    setup = setup_triangles(vertices, triangles, _state(cull, front_face, cull_face))
    kept = {int(t): i for i, t in enumerate(setup.primitive)}
    for t, corner_ids in enumerate(triangles):
        p = [_snapped(vertices[k]) for k in corner_ids]
        area = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1])
        front = area > 0 if front_face == gl.CCW else area < 0
        culled = cull and cull_face in ((gl.FRONT, gl.FRONT_AND_BACK) if front
                                        else (gl.BACK, gl.FRONT_AND_BACK))
        # pixel centres (i + 1/2) inside the snapped box and the scissor box (5, 3, 80, 50)
        xs, ys = [q[0] for q in p], [q[1] for q in p]
        box = (max(math.ceil(Fraction(min(xs), SUBPIXEL) - Fraction(1, 2)), 5),
               max(math.ceil(Fraction(min(ys), SUBPIXEL) - Fraction(1, 2)), 3),
               min(math.floor(Fraction(max(xs), SUBPIXEL) - Fraction(1, 2)), 84),
               min(math.floor(Fraction(max(ys), SUBPIXEL) - Fraction(1, 2)), 52))
        survives = area != 0 and not culled and box[0] <= box[2] and box[1] <= box[3]
        assert (t in kept) == survives, t
        if not survives:
            continue
        i = kept[t]
        assert tuple(setup.bbox[i]) == box
        corners = setup.corners[i]
        assert sorted(corners) == sorted(corner_ids)
        q = [_snapped(vertices[k]) for k in corners]             # counter-clockwise now
        for k in range(3):
            coefficients = [int(e) for e in setup.edges[i, k]]
            a, b = q[(k + 1) % 3], q[(k + 2) % 3]
            values = [coefficients[0] * x + coefficients[1] * y + coefficients[2]
                      for x, y in (a, b, q[k])]
            assert values == [0, 0, abs(area)]
            dx, dy = b[0] - a[0], b[1] - a[1]
            owned = dy < 0 or (dy == 0 and dx > 0)               # left or bottom edge
            assert setup.bias[i, k] == (0 if owned else 1)


def test_setup_is_the_same_for_one_and_two_threads():
    rng = np.random.default_rng(4)
    vertices, triangles = _vertices(rng, 20_000), rng.integers(0, 20_000, (60_000, 3))
    state = _state(True, gl.CCW, gl.BACK)
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = setup_triangles(vertices, triangles, state)
    finally:
        numba.set_num_threads(threads)
    both = setup_triangles(vertices, triangles, state)
    assert len(one) > 1000
    for name in ("corners", "edges", "bias", "bbox", "plane", "depth", "inv_w", "primitive"):
        assert np.array_equal(getattr(one, name), getattr(both, name)), name


def test_a_draw_with_more_vertices_than_int32_corners_hold_is_refused(monkeypatch):
    from softpipe.pipeline import setup
    monkeypatch.setattr(setup, "MAX_VERTICES", 5)
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="vertices: at most 5 per draw, got 6"):
        setup_triangles(_vertices(rng, 6), np.array([[0, 1, 2]]), _state(False, gl.CCW, gl.BACK))
