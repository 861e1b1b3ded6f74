"""Coverage and clipping: which pixel centres a triangle owns (GL 2.1 section 3.5.1, the
shared-edge rule), slivers and degenerate triangles, and clipping in homogeneous space
(section 2.12: w <= 0, the near plane, a guard band for huge triangles)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from softpipe.mesh import Mesh
from softpipe.shapes import checkered_floor

from ..scene import Scene
from . import common, golden

SIZE = common.SIZE
CENTRE = (48.5, 48.5)
"""A pixel centre (window coordinates: column 48, row 48)."""
FAN_DIRECTIONS = ((1, 0), (2, 1), (1, 1), (1, 2), (0, 1), (-1, 2), (-1, 1), (-2, 1),
                  (-1, 0), (-2, -1), (-1, -1), (-1, -2), (0, -1), (1, -2), (1, -1), (2, -1))
"""Spokes with small integer slopes: each passes through a pixel centre every few pixels."""
GRID_ORIGIN, GRID_CELL, GRID_CELLS = 0.5, 11, 8
"""The tie grid's cell edges lie on pixel centres: x, y = 0.5 + 11 k, k = 0..8."""


def pixel_camera(width: int = SIZE, height: int = SIZE) -> list[tuple]:
    """An orthographic camera in window coordinates: a vertex at (x, y) lands on window
    (x, y) (pixel centres at half integers), z in [-1, 1] to window depth (1 - z) / 2."""
    return [("matrix_mode", "PROJECTION"), ("load_identity",),
            ("ortho", 0.0, float(width), 0.0, float(height), -1.0, 1.0),
            ("matrix_mode", "MODELVIEW"), ("load_identity",)]


def flat_triangles(corners) -> Mesh:
    """Triangles with their own vertices, z = 0: ``corners`` (T, 3, 2) window x, y."""
    corners = np.asarray(corners, dtype=float).reshape(-1, 2)
    positions = np.column_stack([corners, np.zeros(len(corners))])
    return Mesh(positions, np.arange(len(corners)).reshape(-1, 3))


def fan_corners() -> np.ndarray:
    """(16, 3, 2): the fan around CENTRE, each spoke ~40 px out to a pixel centre."""
    ends = [np.add(CENTRE, np.multiply(d, round(40 / np.hypot(*d)))) for d in FAN_DIRECTIONS]
    return np.array([[CENTRE, ends[k], ends[(k + 1) % 16]] for k in range(16)])


@lru_cache(maxsize=1)
def _fan_meshes() -> tuple[Mesh, Mesh]:
    corners = fan_corners()
    return flat_triangles(corners[0::2]), flat_triangles(corners[1::2])


def additive(*parts: tuple) -> list[tuple]:
    """Blending ONE, ONE (a pixel hit twice shows the sum of the two colours)."""
    return [("enable", "BLEND"), ("blend_func", "ONE", "ONE"), *parts, ("disable", "BLEND")]


@golden
def coverage_fan() -> Scene:
    even, odd = _fan_meshes()
    calls = [*common.clear(), *pixel_camera(), *additive(
        ("color", 0.5, 0.25, 0.0, 1.0), ("draw", {"mesh": "fan-even", "label": "even"}),
        ("color", 0.0, 0.25, 0.5, 1.0), ("draw", {"mesh": "fan-odd", "label": "odd"}))]
    return Scene("coverage-fan",
                 "Sixteen triangles fanned around a pixel centre, spokes through pixel "
                 "centres, added ONE+ONE: every pixel inside orange or blue, none grey "
                 "(hit twice) or black (a gap), the centre pixel once.",
                 ("fill-rule", "shared-edge"), SIZE, SIZE, calls,
                 meshes={"fan-even": even, "fan-odd": odd})


def grid_corners() -> tuple[np.ndarray, np.ndarray]:
    """The tie grid's lower-right and upper-left triangles, (64, 3, 2) each, counter-
    clockwise; the diagonal runs from the lower left to the upper right of each cell."""
    lower, upper = [], []
    for j in range(GRID_CELLS):
        for i in range(GRID_CELLS):
            x0, y0 = GRID_ORIGIN + GRID_CELL * i, GRID_ORIGIN + GRID_CELL * j
            x1, y1 = x0 + GRID_CELL, y0 + GRID_CELL
            lower.append([(x0, y0), (x1, y0), (x1, y1)])
            upper.append([(x0, y0), (x1, y1), (x0, y1)])
    return np.array(lower), np.array(upper)


@lru_cache(maxsize=1)
def _grid_meshes() -> tuple[Mesh, Mesh]:
    lower, upper = grid_corners()
    return flat_triangles(lower), flat_triangles(upper)


@golden
def coverage_tie_grid() -> Scene:
    lower, upper = _grid_meshes()
    calls = [*common.clear(), *pixel_camera(), *additive(
        ("color", 0.6, 0.2, 0.0, 1.0), ("draw", {"mesh": "grid-lower", "label": "lower"}),
        ("color", 0.0, 0.2, 0.6, 1.0), ("draw", {"mesh": "grid-upper", "label": "upper"}))]
    return Scene("coverage-tie-grid",
                 "An 8x8 grid of 11 px cells, each split on its diagonal, every edge on "
                 "pixel centres, added ONE+ONE: the tie rule gives each centre to one "
                 "triangle (the left column and bottom row in, the right and top out).",
                 ("fill-rule", "top-left", "shared-edge"), SIZE, SIZE, calls,
                 meshes={"grid-lower": lower, "grid-upper": upper})


def sliver_corners() -> np.ndarray:
    """(20, 3, 2): slivers from x = 4 to 92, 0.3 px wide at their far end, 0 at the near
    one, rising at 20 different slopes."""
    rows = []
    for k in range(20):
        y = 6.0 + 4.3 * k
        rise = 9.0 * np.sin(0.7 * k)
        rows.append([(4.0, y), (92.0, y + rise), (92.0, y + rise + 0.3)])
    return np.array(rows)


def degenerate_corners() -> np.ndarray:
    """(6, 3, 2): zero-area triangles over the slivers: three collinear corners along rows
    and diagonals of pixel centres, and triangles with a repeated corner."""
    return np.array([
        [(2.5, 20.5), (50.5, 20.5), (93.5, 20.5)],
        [(2.5, 2.5), (40.5, 40.5), (90.5, 90.5)],
        [(10.5, 80.5), (10.5, 10.5), (10.5, 50.5)],
        [(5.0, 5.0), (90.0, 60.0), (5.0, 5.0)],
        [(30.5, 60.5), (70.5, 30.5), (70.5, 30.5)],
        [(48.5, 48.5), (48.5, 48.5), (48.5, 48.5)]])


@golden
def coverage_slivers() -> Scene:
    calls = [*common.clear(), *pixel_camera(), *additive(
        ("color", 1.0, 0.6, 0.0, 1.0), ("draw", {"mesh": "slivers", "label": "slivers"}),
        ("color", 0.0, 0.0, 1.0, 1.0),
        ("draw", {"mesh": "degenerate", "label": "degenerate"}))]
    return Scene("coverage-slivers",
                 "Twenty slivers under 0.3 px wide light only the pixel centres they "
                 "contain (dotted orange lines); zero-area triangles over them, in blue, "
                 "must light none.",
                 ("fill-rule", "sliver", "degenerate"), SIZE, SIZE, calls,
                 meshes={"slivers": flat_triangles(sliver_corners()),
                         "degenerate": flat_triangles(degenerate_corners())})


def external_triangle() -> Mesh:
    """A clip-space triangle whose third corner has w = -1 (behind the eye), vertex
    colours red, green, blue: only the part with w > 0 exists, an unbounded region whose
    image is bounded by the screen (what dividing by w first would turn inside out)."""
    positions = [(-0.6, -0.4, 0.0, 1.0), (0.6, -0.4, 0.0, 1.0), (0.1, 0.5, 0.0, -1.0)]
    return Mesh(np.array(positions), np.array([[0, 1, 2]]),
                colors=np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]))


@golden
def clip_w_negative() -> Scene:
    calls = [*common.clear(0.1, 0.1, 0.1), ("matrix_mode", "PROJECTION"), ("load_identity",),
             ("matrix_mode", "MODELVIEW"), ("load_identity",),
             ("draw", {"mesh": "external", "label": "external"})]
    return Scene("clip-w-negative",
                 "A clip-space triangle with one corner at w = -1: clipped in homogeneous "
                 "space it fills the screen above the line through its w > 0 corners, "
                 "colours perspective-correct (not an inverted triangle).",
                 ("clip-w", "perspective-interpolation"), SIZE, SIZE, calls,
                 meshes={"external": external_triangle()})


FLOOR_EYE = (0.3, 1.0, 3.0)
BEHIND_EYE = np.array([(-2.5, 0.4, -4.0), (2.5, 0.4, -4.0), (0.5, 0.4, 6.0)])
"""A triangle 0.4 above the floor whose third corner is 3 units behind the eye."""


@golden
def clip_near_plane() -> Scene:
    behind = Mesh(BEHIND_EYE, np.array([[0, 1, 2]]),
                  colors=np.array([[1.0, 0.2, 0.2], [0.2, 1.0, 0.2], [0.2, 0.2, 1.0]]))
    calls = [*common.clear(0.2, 0.3, 0.5), *common.camera(FLOOR_EYE, fovy=60.0, near=0.5,
                                                          far=40.0, center=(0.0, 0.2, 0.0)),
             ("enable", "DEPTH_TEST"), ("draw", {"mesh": "floor", "label": "floor"}),
             ("draw", {"mesh": "behind", "label": "behind"})]
    return Scene("clip-near-plane",
                 "A checkered floor running under and behind the eye, and a colour-"
                 "interpolated triangle with a corner behind the eye: both clipped at the "
                 "near plane, the triangle's colours perspective-correct to the bottom edge.",
                 ("clip-near", "clip-w", "perspective-interpolation"), SIZE, SIZE, calls,
                 meshes={"floor": checkered_floor(16, 16.0), "behind": behind})


HUGE = 1.0e6
"""Far outside the guard band (|x|, |y| <= 32768 px around the viewport's centre)."""


def huge_corners() -> np.ndarray:
    """(2, 3, 2): two triangles a million pixels across sharing the edge from (-HUGE,
    -HUGE + 7) to (HUGE, HUGE + 7), which crosses the screen on a 45-degree line through
    pixel centres (y = x + 7)."""
    a, b = (-HUGE, -HUGE + 7.0), (HUGE, HUGE + 7.0)
    return np.array([[a, (HUGE, -HUGE), b], [a, b, (-HUGE, HUGE)]])


@golden
def clip_guard_band() -> Scene:
    lower, upper = huge_corners()
    calls = [*common.clear(), *pixel_camera(), *additive(
        ("color", 0.6, 0.3, 0.0, 1.0), ("draw", {"mesh": "huge-lower", "label": "lower"}),
        ("color", 0.0, 0.3, 0.6, 1.0), ("draw", {"mesh": "huge-upper", "label": "upper"}))]
    return Scene("clip-guard-band",
                 "Two triangles a million pixels across, clipped to the guard band, share "
                 "an edge on the diagonal y = x + 7 through pixel centres, added ONE+ONE: "
                 "orange below, blue above, no grey or black pixel on the diagonal.",
                 ("guard-band", "shared-edge", "fill-rule"), SIZE, SIZE, calls,
                 meshes={"huge-lower": flat_triangles([lower]),
                         "huge-upper": flat_triangles([upper])})
