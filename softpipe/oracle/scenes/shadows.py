"""A projected planar shadow on a general plane n . x + d = 0 (Vetített árnyék, slide
"általános sík"): M = (P . L) I - L P^T (:func:`softpipe.transforms.projected_shadow`),
clipped to the receiver by the stencil buffer and blended once per pixel."""

from __future__ import annotations

import numpy as np

from softpipe.mesh import Mesh
from softpipe.transforms import projected_shadow

from ..scene import Scene
from . import common, golden

NORMAL = np.array([0.35, 1.0, 0.25]) / np.linalg.norm([0.35, 1.0, 0.25])
POINT = np.array([0.0, -0.6, 0.0])
LIGHT = (1.6, 3.2, 1.2, 1.0)
SUN = (-1.2, 1.6, 0.9, 0.0)
"""A directional light, coming from up, left and in front (w = 0)."""
BALL = (0.0, 0.25, 0.0, 0.45)          # centre and radius of the occluder
EYE = (0.5, 2.4, 4.2)


def tilted_receiver(half_size: float = 1.8) -> Mesh:
    """The square of the plane through POINT with normal NORMAL, two triangles
    counter-clockwise seen from the normal's side."""
    u = np.cross(NORMAL, [0.0, 0.0, 1.0])
    u /= np.linalg.norm(u)
    v = np.cross(NORMAL, u)               # (u, v, n) right-handed: u x v = n
    corners = [POINT + half_size * (a * u + b * v) for a, b in
               ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    return Mesh(np.array(corners), np.array([[0, 1, 2], [0, 2, 3]]),
                normals=np.tile(NORMAL, (4, 1)))


def _shadow_scene(name: str, description: str, probes: tuple[str, ...], light) -> Scene:
    """The ball over the tilted receiver, its shadow by ``light`` (w = 1: a point; w = 0:
    a direction the light comes from), stencil-clipped and blended once."""
    plane = [*NORMAL, -float(NORMAL @ POINT)]
    x, y, z, radius = BALL
    shadow = projected_shadow(plane, light)
    calls = [("clear_color", 0.1, 0.1, 0.15, 1.0), ("clear_depth", 1.0), ("clear_stencil", 0),
             ("clear", "COLOR_BUFFER_BIT|DEPTH_BUFFER_BIT|STENCIL_BUFFER_BIT"),
             *common.camera(EYE, center=(0.0, -0.2, 0.0)),
             ("enable", "DEPTH_TEST"), ("enable", "STENCIL_TEST"),
             ("stencil_func", "ALWAYS", 1, 0xFF), ("stencil_op", "KEEP", "KEEP", "REPLACE"),
             ("color", 0.8, 0.78, 0.65, 1.0),
             ("draw", {"mesh": "receiver", "label": "drawReceiver"}),
             ("disable", "DEPTH_TEST"),                       # coplanar: no z-fighting
             ("stencil_func", "EQUAL", 1, 0xFF), ("stencil_op", "KEEP", "KEEP", "ZERO"),
             ("enable", "BLEND"), ("blend_func", "SRC_ALPHA", "ONE_MINUS_SRC_ALPHA"),
             ("color", 0.0, 0.0, 0.0, 0.6),
             ("push_matrix",), ("mult_matrix", shadow.tolist()),
             ("translate", x, y, z), ("scale", radius, radius, radius),
             ("draw", {"mesh": "ball", "label": "drawShadow"}), ("pop_matrix",),
             ("disable", "BLEND"), ("disable", "STENCIL_TEST"), ("enable", "DEPTH_TEST"),
             ("color", 0.85, 0.3, 0.2, 1.0),
             ("push_matrix",), ("translate", x, y, z), ("scale", radius, radius, radius),
             ("draw", {"mesh": "ball", "label": "drawBall"}), ("pop_matrix",)]
    return Scene(name, description, probes, common.SIZE, common.SIZE, calls,
                 meshes={"receiver": tilted_receiver(), "ball": common.icosphere()})


@golden
def shadow_general_plane() -> Scene:
    return _shadow_scene(
        "shadow-general-plane",
        "A ball's shadow projected onto a tilted plane n . x + d = 0 by the general matrix "
        "(P . L) I - L P^T, stencil-clipped to the receiver and blended once: the dark "
        "ellipse below and away from the light.",
        ("shadow", "general-plane", "stencil", "blend"), LIGHT)


@golden
def shadow_directional_light() -> Scene:
    return _shadow_scene(
        "shadow-directional-light",
        "The same ball and plane lit by a directional light (w = 0, from SUN): the "
        "matrix projects along parallel rays, so the shadow is the ball's outline "
        "stretched along the light's direction, not enlarged by a near light.",
        ("shadow", "general-plane", "directional-light", "stencil", "blend"), SUN)
