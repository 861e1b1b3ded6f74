"""The lecture's two stencil listings as golden scenes, recorded from the listings
themselves (:mod:`softpipe.lecture.mirror`, :mod:`softpipe.lecture.shadow`) by
:func:`~softpipe.oracle.record.recorded_scene`, not copied out by hand."""

from __future__ import annotations

import numpy as np

from softpipe.lecture import mirror, shadow

from ..record import recorded_scene
from ..scene import Scene
from . import golden

WIDTH, HEIGHT = 128, 96
LEVEL_LIGHT = (-30.0, 52.0, -20.0, 1.0)
"""A light among the jet's vertices in height (the turned jet spans y 25.6 to 59): those
above it map to w <= 0 under the shadow matrix (the "anti-shadow" the clipper removes),
those just below it project far across the ground and beyond it."""


def mirror_listing(plane=None, culling: bool = False):
    """The mirror listing under its own view (set_up_view, then mirror)."""
    def replay(ctx) -> None:
        mirror.set_up_view(ctx)
        mirror.mirror(ctx, culling=culling, plane=plane)
    return replay


def shadow_listing(order=shadow.render_scene, light=shadow.LIGHT_POSITION):
    """One of the shadow listing's orders under its own view."""
    def replay(ctx) -> None:
        shadow.set_up_view(ctx)
        order(ctx, light=light)
    return replay


def _mirror_scene(name: str, description: str, plane=None, culling: bool = False) -> Scene:
    return recorded_scene(name, description, ("stencil", "mirror", "blend", "listing"),
                          WIDTH, HEIGHT, mirror_listing(plane, culling),
                          names=[(mirror.ninja_mesh(), "ninja"),
                                 (mirror._floor(), "floor")])


def _shadow_scene(name: str, description: str, probes: tuple[str, ...],
                  order=shadow.render_scene, light=shadow.LIGHT_POSITION) -> Scene:
    return recorded_scene(name, description, ("projected-shadow", "listing", *probes),
                          WIDTH, HEIGHT, shadow_listing(order, light),
                          names=[(shadow.jet_mesh(), "jet"), (shadow._ground(), "ground"),
                                 (shadow._sphere(5.0), "light-sphere")])


@golden
def mirror_floor() -> Scene:
    return _mirror_scene(
        "mirror-floor",
        "The stencil planar mirror (ALWAYS/REPLACE, then EQUAL/KEEP; S(1,-1,1)): the "
        "figure's reflection inside the red floor only, blended SRC_ALPHA.")


@golden
def mirror_tilted() -> Scene:
    return _mirror_scene(
        "mirror-tilted",
        "The same listing with a tilted mirror (glMultMatrixf of the Householder mirror "
        "matrix): the reflection clipped to the tilted square on the viewer's left.",
        plane=mirror.TILTED_MIRROR)


@golden
def mirror_culled() -> Scene:
    return _mirror_scene(
        "mirror-culled",
        "The floor mirror with back faces culled and FRONT culled in the reflected pass "
        "(det S = -1 flips every winding): the same picture as without culling.",
        culling=True)


@golden
def shadow_listing_order() -> Scene:
    return _shadow_scene(
        "shadow-listing-order",
        "The projected shadow, the listing's order (depth test off for the shadow): the "
        "opaque black shadow on the ground, painted over the jet where they overlap.",
        ("depth",))


@golden
def shadow_done_right() -> Scene:
    return _shadow_scene(
        "shadow-done-right",
        "The translucent shadow clipped to the ground and blended once per pixel "
        "(ALWAYS/REPLACE, then EQUAL with ZERO on pass): a uniformly half-dark shadow.",
        ("stencil", "blend"), order=shadow.render_scene_done_right)


@golden
def shadow_light_level() -> Scene:
    return _shadow_scene(
        "shadow-light-level",
        "A light level with the jet: vertices above it get w <= 0 under the shadow "
        "matrix and are clipped; the rest cast a huge shadow, lower right, off the ground.",
        ("stencil", "blend", "clip-w", "guard-band"), order=shadow.render_scene_done_right,
        light=np.array(LEVEL_LIGHT))
