"""Projected planar shadows (lecture section 4): the replay of the lecture's shadow scene
(softpipe.lecture.shadow) over an animation of a moving light, scored on the ground's and
the sky's pixels against the exact shadow footprint by ray casting, and by the IoU of the
shadowed pixels; measured are the listing's and the text's drawing orders, the shadow
clipped with the stencil and blended once, and the shadow cached in a texture refreshed
every frame, every 4th frame or once."""

from __future__ import annotations

import numpy as np
import trimesh

import softpipe as sp
from softpipe.lecture import shadow

from .. import references as ref
from .common import Setup, Variant, read_image

SHADOW_FRAMES = 8
SHADOW_LIGHT_STEP = np.array([4.0, 0.0, 0.0, 0.0])
"""The animation: the light moves this far along x each frame."""
GROUND_RGB, SKY_RGB = np.array([0.35, 0.6, 0.3]), np.array([0.55, 0.7, 0.9])


def _shadow_lights() -> list[np.ndarray]:
    return [shadow.LIGHT_POSITION + k * SHADOW_LIGHT_STEP for k in range(SHADOW_FRAMES)]


def _jet_world() -> np.ndarray:
    """The jet's triangles in world space: glRotatef(xRot, 1, 0, 0) glRotatef(yRot, 0, 1, 0)."""
    rotate = trimesh.transformations.rotation_matrix
    model = (rotate(np.radians(shadow.X_ROT), (1, 0, 0))
             @ rotate(np.radians(shadow.Y_ROT), (0, 1, 0)))
    jet = shadow.jet_mesh()
    positions = jet.positions @ model[:3, :3].T + model[:3, 3]
    return positions[jet.triangles]


def shadow_reference(size, light, samples: int = ref.DEFAULT_SAMPLES):
    """One frame of the shadow scene without the jet's own pixels: per ray the ground
    square y = 0 (|x|, |z| <= 140) or the sky; a ground point is in shadow where the
    segment from it to the light meets the jet (ray casting, exact footprint), and then
    its colour is half the ground's (the shadow colour (0, 0, 0, 0.5) blended once).

    Returns (image, unshadowed image, shadow coverage (H, W), object pixels (H, W) bool:
    those any ray of which meets the jet or the light's sphere, and their neighbours).
    """
    camera = ref.Camera((0.0, 160.0, 260.0), (0.0, 20.0, 0.0), (0.0, 1.0, 0.0), 45.0, *size)
    jet = _jet_world()
    bulb = trimesh.creation.uv_sphere(5.0, count=(10, 10))       # glutSolidSphere(5, 10, 10)
    objects = np.concatenate([jet, bulb.vertices[bulb.faces] + light[:3]])
    eye = np.asarray(camera.eye)
    _, on_object = ref.cast(camera, samples, eye, eye + camera.window_rays(samples), objects,
                            (0.0, np.inf))
    ground, hit = ref.plane_hits(camera, samples, (0, 0, 0), (0, 1, 0))
    half = shadow.GROUND_HALF_SIZE
    hit &= (np.abs(ground[..., 0]) <= half) & (np.abs(ground[..., 2]) <= half)
    targets = np.where(hit[..., None], ground, np.nan)
    _, blocker = ref.cast(camera, samples, light[:3], targets, jet, (1e-9, 1.0 - 1e-9),
                          through_plane_y=0.0)
    shadowed = blocker >= 0
    lit = np.where(hit[..., None], GROUND_RGB, SKY_RGB)
    rgb = np.where(shadowed[..., None], 0.5 * lit, lit)
    ones = np.ones(hit.shape + (1,))
    image = ref.resolve(np.concatenate([rgb, ones], axis=-1), samples)
    unshadowed = ref.resolve(np.concatenate([lit, ones], axis=-1), samples)
    coverage = ref.resolve(shadowed[..., None].astype(float), samples)[..., 0]
    touched = ref.resolve((on_object >= 0)[..., None].astype(float), samples)[..., 0] > 0
    padded = np.pad(touched, 1)
    near = np.zeros_like(touched)
    for dy in range(3):
        for dx in range(3):
            near |= padded[dy:dy + touched.shape[0], dx:dx + touched.shape[1]]
    return image, unshadowed, coverage, near


class _Refreshed:
    """Stands in for softpipe/lecture/shadow.py's ShadowTexture: asks it for the texture of the
    light only every ``every`` frames, keeping the stale texture in between (a cache
    refreshed on a budget, not on every change)."""

    def __init__(self, cache, every: int):
        self.cache, self.every, self.frame, self.light = cache, every, 0, None

    def texture(self, light, *args):
        if self.frame % self.every == 0:
            self.light = light
        self.frame += 1
        return self.cache.texture(self.light, *args)


def make_shadow(size) -> Setup:
    lights = _shadow_lights()
    frames = [shadow_reference(size, light) for light in lights]
    objects = np.zeros(frames[0][3].shape, dtype=bool)     # any light's frame's objects
    for frame in frames:
        objects |= frame[3]
    mask = ~objects

    def every_frame(order):
        ctx = sp.Context(*size)

        def run():
            images = []
            for light in lights:
                shadow.set_up_view(ctx)
                order(ctx, light)
                images.append(read_image(ctx))
            return images
        return run

    def cached(texels, every):
        ctx = sp.Context(*size)

        def run():
            cache = _Refreshed(shadow.ShadowTexture(texels), every)
            images = []
            for light in lights:
                shadow.set_up_view(ctx)
                shadow.render_scene_cached(ctx, cache, light)
                images.append(read_image(ctx))
            return images
        return run

    def shadowed(image, k):
        return np.max(np.abs(image[..., :3] - frames[k][1][..., :3]), axis=-1) > 0.1

    variants = [
        Variant("every frame, listing order", every_frame(shadow.render_scene),
                "opaque black (blending off), not clipped to the ground"),
        Variant("every frame, text order", every_frame(shadow.render_scene_text_order),
                "opaque black, not clipped"),
        Variant("every frame, stencil-clipped, blended once",
                every_frame(shadow.render_scene_done_right)),
        Variant("cached 512, re-rendered every frame", cached(512, 1)),
        Variant("cached 512, re-rendered every 4th frame", cached(512, 4)),
        Variant("cached 512, rendered once", cached(512, SHADOW_FRAMES)),
        Variant("cached 1024, re-rendered every 4th frame", cached(1024, 4)),
    ]
    return Setup([frame[0] for frame in frames], mask, variants,
                 shadow_masks=(lambda image, k: shadowed(image, k) & mask,
                               [(frame[2] >= 0.5) & mask for frame in frames]))
