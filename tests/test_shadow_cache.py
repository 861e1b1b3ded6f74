"""The projected shadow cached in a texture (softpipe/lecture/shadow.py, ShadowTexture): rendered
again only when the light, the jet or the ground moves, and equal to the shadow drawn
every frame up to the texture's resolution."""

import numpy as np
import pytest

import softpipe as sp
from softpipe.lecture import shadow
from tests.conftest import pixel_difference, shadow_coverage, shadow_replay

SIZE = (320, 240)


def frame(cache, eye=(0.0, 160.0, 260.0), size=SIZE, **pose):
    ctx = sp.Context(*size)
    shadow.set_up_view(ctx, eye=eye)
    shadow.render_scene_cached(ctx, cache, **pose)
    return ctx


def animate(changes, frames=10, size=(64, 48)):
    """Renders of the cache over ``frames`` frames with the camera moving every frame;
    ``changes(k)`` gives frame k's pose (light, model, rotation, centre)."""
    cache = shadow.ShadowTexture(size=128)
    for k in range(frames):
        eye = (200.0 * np.sin(0.3 * k), 160.0, 260.0 * np.cos(0.3 * k))
        frame(cache, eye=eye, size=size, **changes(k))
    return cache.renders


def moved_light(k):
    return shadow.LIGHT_POSITION + [10.0 * ((k >= 3) + (k >= 7)), 0.0, 0.0, 0.0]


def test_the_texture_is_rendered_again_only_when_the_light_the_jet_or_the_ground_moves():
    assert animate(lambda k: {}) == 1                                   # only the camera
    assert animate(lambda k: {"light": moved_light(k)}) == 3            # frames 0, 3, 7
    assert animate(lambda k: {"rotation": (shadow.X_ROT, shadow.Y_ROT + 10.0 * (k >= 4))}) == 2
    assert animate(lambda k: {"centre": (0.0, 0.0, -15.0 * (k >= 6))}) == 2
    other_jet = sp.Mesh(shadow.jet_mesh().positions * 0.8, shadow.jet_mesh().triangles)
    assert animate(lambda k: {"model": other_jet if k >= 5 else None}) == 2
    # the same values again, as new objects, are no move
    assert animate(lambda k: {"light": list(map(float, shadow.LIGHT_POSITION)),
                              "rotation": [shadow.X_ROT, shadow.Y_ROT]}) == 1


def near_edge(mask):
    """Pixels within one pixel (8-neighbourhood) of both ``mask`` and its complement."""
    def grown(m):
        out = m.copy()
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                out |= np.roll(np.roll(m, dy, axis=0), dx, axis=1)
        return out
    return grown(mask) & grown(~mask)


def test_the_cached_shadow_equals_the_shadow_drawn_every_frame_but_at_its_edge():
    """A texel is 2 * 140 / 1024 = 0.27 ground units, under a third of a screen pixel here,
    so the texture's shadow edge lies within a pixel of the true one: only pixels along
    the edge may differ (bilinear texels from both sides); everywhere else the texture
    holds the same unorm8 values the every-frame draw blends, to rounding (1/255)."""
    cached = frame(shadow.ShadowTexture()).read_pixels()
    every = shadow_replay(shadow.render_scene_done_right, SIZE)
    difference = pixel_difference(cached, every.read_pixels())

    shade = shadow_coverage(shadow._draw_shadow, SIZE)
    edge = near_edge(shade)
    assert shade.sum() > 3000
    assert difference[~edge].max() <= 1
    assert (difference > 2).mean() < 0.005                     # measured 0.21 %
    assert (difference[edge] > 2).mean() < 0.2                  # measured 11 % of the edge


def test_the_texture_holds_the_ground_and_its_shadow_seen_from_above():
    texture = shadow.ShadowTexture(size=64).texture()
    image = texture.levels[0].astype(np.float64) * 255
    ground = np.array([0.35, 0.6, 0.3]) * 255                  # unlit, to unorm8 rounding
    assert image.shape == (64, 64, 4)
    lit = np.all(np.abs(image[..., :3] - ground) <= 1, axis=-1) & (image[..., 3] == 255)
    shaded = np.all(np.abs(image[..., :3] - ground / 2) <= 1.5, axis=-1)   # blended once
    assert np.all(lit | shaded) and 40 < shaded.sum() < 1500
    # the light is at x < 0, z < 0: the shadow falls towards +x, +z from the jet, i.e.
    # right (s > 1/2) and towards t < 1/2 (t = (h - z) / 2h)
    rows, cols = np.nonzero(shaded)
    assert cols.mean() > 32 and rows.mean() < 32


@pytest.mark.parametrize("kwargs, error", [
    ({"size": 0}, ValueError), ({"size": 2.5}, TypeError), ({"context_type": object}, TypeError)])
def test_bad_cache_arguments_are_refused(kwargs, error):
    with pytest.raises(error):
        shadow.ShadowTexture(**kwargs)


def test_bad_poses_are_refused_naming_the_parameter():
    cache = shadow.ShadowTexture(size=8)
    with pytest.raises(ValueError, match="light"):
        cache.texture(light=(1.0, 2.0, 3.0))
    with pytest.raises(ValueError, match="centre"):
        cache.texture(centre=(0.0, np.nan, 0.0))
    assert cache.renders == 0
