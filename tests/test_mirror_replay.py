"""The planar-mirror replay (softpipe/lecture/mirror.py) against an independent composition and
against the same calls drawn by llvmpipe."""

import numpy as np
import pytest

import softpipe as sp
from softpipe.lecture import mirror
from softpipe.pipeline.fragment_ops import to_unorm8
from tests.conftest import agreement, mirror_part, mirror_replay, pixel_difference

SIZE = (160, 120)


PLANES = [pytest.param(None, id="floor"), pytest.param(mirror.TILTED_MIRROR, id="tilted")]


def replay(context_type=sp.Context, culling=False, plane=None):
    return mirror_replay(context_type(*SIZE), culling=culling, plane=plane)


def separate(draw, hdr=False, reflected=False, plane=None):
    """One scene function drawn alone under the replay's camera (:func:`mirror_part`)."""
    return mirror_part(draw, SIZE, hdr=hdr, reflected=reflected, plane=plane)


@pytest.mark.parametrize("plane", PLANES)
def test_mirror_replay_equals_an_independent_composition(plane):
    ctx = replay(plane=plane)
    floor_mask = separate_floor_mask(plane)
    reflection = separate(mirror.drawNinja, reflected=True, plane=plane)
    reflected_rgba = reflection.read_pixels()
    reflected_covered = reflection.read_depth() < 1.0

    def red_floor(c):
        c.color(0.7, 0.0, 0.0, 0.4)
        mirror.drawFloor(c, plane)
    floor_colour = separate(red_floor, hdr=True).read_pixels_float().astype(np.float64)
    ninja = separate(mirror.drawNinja)
    ninja_covered = ninja.read_depth() < 1.0

    clear = np.rint(np.array([0.05, 0.05, 0.1, 1.0]) * 255).astype(np.uint8)
    expected = np.broadcast_to(clear, (*reversed(SIZE), 4)).copy()
    inside = floor_mask & reflected_covered                 # the reflection, clipped
    expected[inside] = reflected_rgba[inside]
    # blend the floor, GL's SRC_ALPHA / ONE_MINUS_SRC_ALPHA, on 8-bit destination values
    src = np.clip(floor_colour[floor_mask], 0.0, 1.0)
    dst = expected[floor_mask].astype(np.float64) / 255.0
    alpha = src[:, 3:4]
    blended = src * alpha + dst * (1.0 - alpha)
    expected[floor_mask] = np.vectorize(to_unorm8)(blended).astype(np.uint8)
    expected[ninja_covered] = ninja.read_pixels()[ninja_covered]
    image = ctx.read_pixels()
    assert floor_mask.sum() > 2500 and inside.sum() > 200 and ninja_covered.sum() > 1000
    assert np.array_equal(image, expected)


def separate_floor_mask(plane=None):
    return separate(lambda ctx: mirror.drawFloor(ctx, plane)).read_depth() < 1.0


@pytest.mark.parametrize("plane", PLANES)
def test_no_reflected_pixel_falls_outside_the_floor(plane):
    ctx = replay(plane=plane)
    outside = ~separate_floor_mask(plane) & ~(separate(mirror.drawNinja).read_depth() < 1.0)
    clear = np.rint(np.array([0.05, 0.05, 0.1, 1.0]) * 255)
    assert np.all(ctx.read_pixels()[outside] == clear)
    # and the unclipped reflection does reach outside the mirror at this view
    reflected = separate(mirror.drawNinja, reflected=True, plane=plane).read_depth() < 1.0
    assert (reflected & outside).sum() > 30


def test_the_tilted_mirror_frame_puts_the_square_in_the_plane():
    normal, point = mirror.TILTED_MIRROR
    frame = mirror.plane_frame(normal, point)
    assert np.allclose(frame[:3, :3].T @ frame[:3, :3], np.eye(3))
    assert np.isclose(np.linalg.det(frame[:3, :3]), 1.0)
    n = np.array(normal) / np.linalg.norm(normal)
    corners = mirror._floor().positions @ frame[:3, :3].T + frame[:3, 3]
    assert np.allclose((corners - point) @ n, 0.0)
    # the figure stands wholly in front of the mirror (no reflected point in front of it)
    assert np.all((mirror.ninja_mesh().positions - point) @ n > 0.0)


def test_the_culling_flip_keeps_the_image_and_culling_without_it_does_not():
    plain = replay().read_pixels()
    assert np.array_equal(replay(culling=True).read_pixels(), plain)

    ctx = sp.Context(*SIZE)
    mirror.set_up_view(ctx)
    ctx.enable(sp.CULL_FACE)                              # BACK culling through the mirror
    ctx.enable(sp.DEPTH_TEST)
    ctx.scale(1.0, -1.0, 1.0)
    mirror.setLightSourcePositions(ctx)
    mirror.drawNinja(ctx)
    wrong = ctx.read_pixels()
    right = separate(mirror.drawNinja, reflected=True).read_pixels()
    assert (pixel_difference(wrong, right) > 8).sum() > 200


@pytest.mark.parametrize("plane", PLANES)
@pytest.mark.parametrize("culling", [False, True])
def test_mirror_replay_agrees_with_llvmpipe(culling, plane, gl_twin):
    theirs = replay(gl_twin, culling=culling, plane=plane).read_pixels()
    ours = replay(culling=culling, plane=plane).read_pixels()
    assert agreement(ours, theirs) >= 0.995


def test_a_figure_callable_draws_in_the_figures_place_mirrored_then_not():
    """``figure`` replaces drawNinja in both passes: first under S(1, -1, 1) (determinant
    -1), then under the camera alone, each time inside the stencil state of its pass."""
    ctx = sp.Context(64, 48)
    mirror.set_up_view(ctx)
    seen = []
    mirror.mirror(ctx, figure=lambda ctx: seen.append(
        (np.sign(np.linalg.det(ctx.get_matrix(sp.MODELVIEW)[:3, :3])),
         ctx.is_enabled(sp.STENCIL_TEST))))
    assert seen == [(-1.0, True), (1.0, False)]


def test_a_figure_that_is_not_callable_is_refused_before_any_state_changes():
    ctx = sp.Context(32, 24)
    with pytest.raises(TypeError, match="figure"):
        mirror.mirror(ctx, figure="ninja")
    assert not ctx.is_enabled(sp.STENCIL_TEST)
