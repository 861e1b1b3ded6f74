"""Mip-level selection (GL 4.6 8.14): a checkered floor receding to the horizon, drawn
with DECAL, so lambda grows from about 0 at the bottom of the picture to the top level
near the horizon."""

from __future__ import annotations

import softpipe.constants as gl
from softpipe.shapes import wall
from softpipe.textures import checker_decal

from ..scene import ProgramSpec, Scene
from . import common, golden

EYE = (0.0, 1.0, 2.0)
HORIZON = (0.0, 0.72, -10.0)
"""Looked at: the horizon lies in the picture's upper part."""
FLOOR_HALF = 24.0
"""The floor spans |x|, |z| <= FLOOR_HALF; its texture once over all of it."""
CELLS = 64
"""Checker squares along each side of the 256-texel texture (4 texels each): a square
is 0.75 units of floor, and level 3 on (2 x 2 averages of level 2) is uniform grey."""


def floor_scene(name: str, description: str, min_filter: str,
                mag_filter: str = "LINEAR") -> Scene:
    calls = [*common.clear(0.1, 0.1, 0.3), *common.camera(EYE, fovy=50.0, far=60.0,
                                                          center=HORIZON),
             ("enable", "DEPTH_TEST"), ("rotate", -90.0, 1.0, 0.0, 0.0),
             ("scale", FLOOR_HALF, FLOOR_HALF, 1.0),
             ("draw", {"mesh": "floor", "program": "decal",
                       "textures": {"decalMap": "checker"}, "label": "drawFloor"})]
    checker = checker_decal(256, CELLS, min_filter=getattr(gl, min_filter),
                            mag_filter=getattr(gl, mag_filter))
    return Scene(name, description, ("mip-level", "decal", min_filter.lower()), common.SIZE,
                 common.SIZE, tuple(calls), meshes={"floor": wall(1.0, cells=8)},
                 textures={"checker": checker}, programs={"decal": ProgramSpec("DECAL")})


@golden
def mip_floor_linear() -> Scene:
    return floor_scene(
        "mip-floor-linear",
        "A LINEAR_MIPMAP_LINEAR checker floor receding to the horizon: sharp squares at "
        "the bottom, blending smoothly through the levels into uniform grey towards the "
        "horizon (the upper third).", "LINEAR_MIPMAP_LINEAR")


@golden
def mip_floor_nearest() -> Scene:
    return floor_scene(
        "mip-floor-nearest",
        "The same floor with NEAREST_MIPMAP_NEAREST: one level per pixel, so the level "
        "changes are visible bands across the floor and the far floor is the upper "
        "levels' uniform grey. Magnification is NEAREST too: with LINEAR, GL 2.1's "
        "switch-over c = 1/2 (softpipe's) and c = 0 (llvmpipe's, Vulkan's) differ for "
        "0 < lambda <= 1/2, which this suite does not judge.",
        "NEAREST_MIPMAP_NEAREST", mag_filter="NEAREST")
