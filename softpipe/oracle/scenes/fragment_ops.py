"""Per-fragment operations the listings rest on (GL 2.1 section 4.1): the depth test's
functions with equal depths, the depth mask, the depth range, polygon offset (3.5.5),
the stencil functions, operations and write mask, and the listings' blend factors."""

from __future__ import annotations

import numpy as np

from softpipe.mesh import Mesh

from ..scene import Scene
from . import common, golden
from .rasterization import SIZE, pixel_camera


def rect(x0: float, y0: float, x1: float, y1: float, z0: float = 0.0,
         z1: float | None = None) -> Mesh:
    """The window rectangle [x0, x1] x [y0, y1] (two triangles, counter-clockwise) at
    z = z0 along its bottom and z1 (default z0) along its top: a slope in depth."""
    z1 = z0 if z1 is None else z1
    positions = np.array([(x0, y0, z0), (x1, y0, z0), (x1, y1, z1), (x0, y1, z1)])
    return Mesh(positions, np.array([[0, 1, 2], [0, 2, 3]]))


def _draw(mesh: str, *rgba: float, label: str | None = None) -> list[tuple]:
    return [("color", *rgba), ("draw", {"mesh": mesh, "label": label or mesh})]


def _clear_all() -> list[tuple]:
    return [("clear_color", 0.0, 0.0, 0.0, 1.0), ("clear_depth", 1.0), ("clear_stencil", 0),
            ("clear", "COLOR_BUFFER_BIT|DEPTH_BUFFER_BIT|STENCIL_BUFFER_BIT")]


@golden
def depth_equal_ties() -> Scene:
    calls = [*common.clear(), *pixel_camera(), ("enable", "DEPTH_TEST"),
             ("depth_func", "LESS"), *_draw("left", 0.5, 0.5, 0.5, 1.0, label="left-grey"),
             *_draw("right", 0.5, 0.5, 0.5, 1.0, label="right-grey"),
             *_draw("left", 1.0, 0.0, 0.0, 1.0, label="left-red-less"),
             ("depth_func", "LEQUAL"),
             *_draw("right", 0.0, 1.0, 0.0, 1.0, label="right-green-lequal"),
             ("depth_func", "LESS")]
    return Scene("depth-equal-ties",
                 "Each half drawn twice with the same depths (sloped): the second draw fails "
                 "LESS on the left (grey stays) and passes LEQUAL on the right (green).",
                 ("depth-func", "invariance"), SIZE, SIZE, calls,
                 meshes={"left": rect(0.0, 0.0, 48.0, 96.0, -0.7, 0.6),
                         "right": rect(48.0, 0.0, 96.0, 96.0, -0.7, 0.6)})


@golden
def depth_mask_range() -> Scene:
    calls = [*common.clear(), *pixel_camera(), ("enable", "DEPTH_TEST"),
             ("depth_mask", False), *_draw("near-a", 0.0, 0.3, 1.0, 1.0),
             ("depth_mask", True), *_draw("far-a", 1.0, 0.9, 0.0, 1.0),
             *_draw("near-b", 0.0, 0.3, 1.0, 1.0), *_draw("far-b", 1.0, 0.9, 0.0, 1.0),
             ("depth_range", 0.0, 0.2), *_draw("far-c", 1.0, 0.0, 1.0, 1.0),
             ("depth_range", 0.5, 1.0), *_draw("near-c", 0.0, 1.0, 1.0, 1.0),
             ("depth_range", 0.0, 1.0)]
    return Scene("depth-mask-range",
                 "Three bands, a near quad then a far one: the left's near quad leaves no "
                 "depth (mask off, yellow wins); the middle keeps blue; on the right depth "
                 "ranges put the far quad ahead (magenta wins over cyan).",
                 ("depth-mask", "depth-range"), SIZE, SIZE, calls,
                 meshes={"near-a": rect(4.0, 8.0, 30.0, 88.0, 0.8),
                         "far-a": rect(4.0, 20.0, 30.0, 76.0, -0.8),
                         "near-b": rect(35.0, 8.0, 61.0, 88.0, 0.8),
                         "far-b": rect(35.0, 20.0, 61.0, 76.0, -0.8),
                         "far-c": rect(66.0, 20.0, 92.0, 76.0, -0.9),
                         "near-c": rect(66.0, 8.0, 92.0, 88.0, 0.9)})


@golden
def polygon_offset() -> Scene:
    calls = [*common.clear(), *pixel_camera(), ("enable", "DEPTH_TEST"),
             *_draw("base", 0.5, 0.5, 0.5, 1.0), ("enable", "POLYGON_OFFSET_FILL"),
             ("polygon_offset", -2.0, -2.0), *_draw("decal-left", 1.0, 0.1, 0.1, 1.0),
             ("polygon_offset", 2.0, 2.0), *_draw("decal-right", 0.1, 1.0, 0.1, 1.0),
             ("disable", "POLYGON_OFFSET_FILL")]
    return Scene("polygon-offset",
                 "Two decals coplanar with a steeply sloped grey plane (other vertices, so "
                 "their depths round differently): offset (-2, -2) shows the left one red "
                 "everywhere, (2, 2) hides the right one entirely.",
                 ("polygon-offset", "depth-func"), SIZE, SIZE, calls,
                 meshes={"base": rect(0.0, 0.0, 96.0, 96.0, -0.9, 0.9),
                         "decal-left": rect(8.0, 10.0, 44.0, 86.0, -0.9 + 1.8 * 10 / 96,
                                            -0.9 + 1.8 * 86 / 96),
                         "decal-right": rect(52.0, 10.0, 88.0, 86.0, -0.9 + 1.8 * 10 / 96,
                                             -0.9 + 1.8 * 86 / 96)})


def octagon(cx: float, cy: float, radius: float) -> Mesh:
    """A regular octagon as a fan of six triangles, z = 0."""
    angles = np.pi / 8 + np.arange(8) * np.pi / 4
    positions = np.column_stack([cx + radius * np.cos(angles), cy + radius * np.sin(angles),
                                 np.zeros(8)])
    return Mesh(positions, np.array([[0, k, k + 1] for k in range(1, 7)]))


@golden
def stencil_mirror_ops() -> Scene:
    calls = [*_clear_all(), *pixel_camera(), ("enable", "STENCIL_TEST"),
             ("color_mask", False, False, False, False),
             ("stencil_op", "REPLACE", "REPLACE", "REPLACE"),
             ("stencil_func", "ALWAYS", 1, 0xFFFFFFFF), *_draw("octagon", 1.0, 1.0, 1.0, 1.0),
             ("color_mask", True, True, True, True),
             ("stencil_func", "EQUAL", 1, 0xFFFFFFFF), ("stencil_op", "KEEP", "KEEP", "KEEP"),
             *_draw("screen", 0.9, 0.2, 0.1, 1.0, label="inside"),
             ("stencil_func", "NOTEQUAL", 1, 0xFFFFFFFF),
             *_draw("screen", 0.1, 0.2, 0.6, 1.0, label="outside"),
             ("disable", "STENCIL_TEST")]
    return Scene("stencil-mirror-ops",
                 "The mirror's stencil ops: an octagon written ALWAYS/REPLACE with colour "
                 "masked off, then full-screen quads with EQUAL/KEEP (red inside) and "
                 "NOTEQUAL (blue outside).",
                 ("stencil", "color-mask"), SIZE, SIZE, calls,
                 meshes={"octagon": octagon(48.0, 48.0, 38.0),
                         "screen": rect(0.0, 0.0, 96.0, 96.0)})


def bowtie(x0: float) -> Mesh:
    """Two overlapping triangles in the band [x0, x0 + 28]: a shadow's overlapping faces."""
    positions = np.array([(x0, 12.0, 0.0), (x0 + 28.0, 12.0, 0.0), (x0 + 10.0, 84.0, 0.0),
                          (x0 + 28.0, 84.0, 0.0), (x0, 84.0, 0.0), (x0 + 18.0, 12.0, 0.0)])
    return Mesh(positions, np.array([[0, 1, 2], [3, 4, 5]]))


@golden
def stencil_shadow_once() -> Scene:
    shadow = [("enable", "BLEND"), ("blend_func", "SRC_ALPHA", "ONE_MINUS_SRC_ALPHA"),
              ("color", 0.0, 0.0, 0.0, 0.5)]
    calls = [*_clear_all(), *pixel_camera(), ("enable", "STENCIL_TEST"),
             ("stencil_func", "ALWAYS", 1, 0xFF), ("stencil_op", "KEEP", "KEEP", "REPLACE"),
             *_draw("ground", 0.3, 0.8, 0.3, 1.0), *shadow,
             ("stencil_func", "EQUAL", 1, 0xFF), ("stencil_op", "KEEP", "KEEP", "ZERO"),
             ("draw", {"mesh": "left", "label": "equal-zero"}),
             ("stencil_op", "KEEP", "KEEP", "INCR"),
             ("draw", {"mesh": "middle", "label": "equal-incr"}),
             ("disable", "STENCIL_TEST"), ("draw", {"mesh": "right", "label": "no-stencil"}),
             ("disable", "BLEND")]
    return Scene("stencil-shadow-once",
                 "A half-transparent shadow of two overlapping triangles on stencilled "
                 "ground: blended once per pixel with EQUAL/ZERO (left) and EQUAL/INCR "
                 "(middle), twice where they overlap without the stencil (right, darker).",
                 ("stencil", "blend", "projected-shadow"), SIZE, SIZE, calls,
                 meshes={"ground": rect(0.0, 0.0, 96.0, 96.0), "left": bowtie(2.0),
                         "middle": bowtie(34.0), "right": bowtie(66.0)})


@golden
def stencil_write_mask() -> Scene:
    calls = [*_clear_all(), *pixel_camera(), ("enable", "STENCIL_TEST"),
             ("stencil_mask", 0x0F), ("stencil_func", "ALWAYS", 0xFF, 0xFF),
             ("stencil_op", "KEEP", "KEEP", "REPLACE"),
             *_draw("left", 0.2, 0.2, 0.2, 1.0), ("stencil_mask", 0xFF),
             ("stencil_op", "KEEP", "KEEP", "KEEP"),
             ("stencil_func", "EQUAL", 0x0F, 0xFF), *_draw("top", 0.9, 0.2, 0.1, 1.0),
             ("stencil_func", "EQUAL", 0xFF, 0xFF), *_draw("screen", 0.1, 0.2, 0.9, 1.0),
             ("stencil_func", "EQUAL", 0x3F, 0x0F), *_draw("bottom", 0.1, 0.8, 0.2, 1.0),
             ("disable", "STENCIL_TEST")]
    return Scene("stencil-write-mask",
                 "Stencil 0xFF written through write mask 0x0F on the left half stores "
                 "0x0F: EQUAL 0x0F passes there (red, top left), EQUAL 0xFF nowhere (no "
                 "blue), EQUAL 0x3F under compare mask 0x0F again (green, bottom left).",
                 ("stencil", "stencil-mask"), SIZE, SIZE, calls,
                 meshes={"left": rect(0.0, 0.0, 48.0, 96.0), "top": rect(0.0, 48.0, 96.0, 96.0),
                         "bottom": rect(0.0, 0.0, 96.0, 48.0),
                         "screen": rect(0.0, 0.0, 96.0, 96.0)})


@golden
def blend_factors() -> Scene:
    calls = [*common.clear(0.9, 0.9, 0.9), *pixel_camera(), ("enable", "BLEND"),
             ("blend_func", "SRC_ALPHA", "ONE_MINUS_SRC_ALPHA"),
             *_draw("over-a", 1.0, 0.0, 0.0, 0.6), *_draw("over-b", 0.0, 0.0, 1.0, 0.4),
             ("disable", "BLEND"), *_draw("black", 0.0, 0.0, 0.0, 1.0),
             ("enable", "BLEND"), ("blend_func", "ONE", "ONE"),
             *_draw("add-a", 0.6, 0.1, 0.0, 1.0), *_draw("add-b", 0.0, 0.3, 0.5, 1.0),
             ("disable", "BLEND")]
    return Scene("blend-factors",
                 "The listings' blend pairs: SRC_ALPHA, ONE_MINUS_SRC_ALPHA over light grey "
                 "(left: red 0.6 under blue 0.4, their overlap purple) and ONE, ONE on black "
                 "(right: orange plus blue, their overlap the sum).",
                 ("blend",), SIZE, SIZE, calls,
                 meshes={"over-a": rect(4.0, 10.0, 34.0, 70.0),
                         "over-b": rect(18.0, 26.0, 44.0, 86.0),
                         "black": rect(48.0, 0.0, 96.0, 96.0),
                         "add-a": rect(52.0, 10.0, 82.0, 70.0),
                         "add-b": rect(66.0, 26.0, 92.0, 86.0)})
