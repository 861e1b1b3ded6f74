"""Planar reflection with the stencil buffer (lecture section 3a): the replay of the
lecture's mirror listing (softpipe.lecture.mirror), lighting off, scored on every pixel
against ray casting of the figure, the floor and the reflected rays; measured are the
listing, its front-face culling in the mirrored pass, the listing less its stencil test
and 4x supersampling."""

from __future__ import annotations

import numpy as np

import softpipe as sp
from softpipe.lecture import mirror

from .. import references as ref
from .common import Image, Setup, Variant, downsample, read_image

MIRROR_EYE, MIRROR_CENTER = (0.0, 2.2, 4.6), (0.0, 0.3, 0.0)
FLOOR_RGBA = np.array([0.7, 0.0, 0.0, 0.4])


def mirror_reference(size, samples: int = ref.DEFAULT_SAMPLES) -> Image:
    """The mirror listing's image with lighting off, by ray casting: per ray the nearest
    of the figure (its vertex colour) and the floor square; on the floor, the reflected
    ray (from the floor point along reflect(d, (0, 1, 0)), i.e. toward it from the eye
    mirrored in y = 0) is cast against the figure, and the floor's colour blended over
    what it finds (or the clear colour) with alpha 0.4."""
    camera = ref.Camera(MIRROR_EYE, MIRROR_CENTER, (0.0, 1.0, 0.0), 40.0, *size)
    figure = mirror.ninja_mesh()
    triangles = figure.positions[figure.triangles]
    assert figure.colors is not None                  # the ninja has vertex colours
    colors = figure.colors[figure.triangles[:, 0], :3]
    clear = np.array([0.05, 0.05, 0.1])
    eye = np.asarray(MIRROR_EYE)
    rays = camera.window_rays(samples)
    t_fig, hit_fig = ref.cast(camera, samples, eye, eye + rays, triangles, (0.0, np.inf))
    floor, on_plane = ref.plane_hits(camera, samples, (0, 0, 0), (0, 1, 0))
    half = mirror.FLOOR_HALF_SIZE
    on_floor = on_plane & (np.abs(floor[..., 0]) <= half) & (np.abs(floor[..., 2]) <= half)
    t_floor = np.linalg.norm(floor - eye, axis=-1)
    floor_visible = on_floor & ((hit_fig < 0) | (t_floor < t_fig))
    mirrored_eye = eye * np.array([1.0, -1.0, 1.0])
    targets = np.where(floor_visible[..., None], floor, np.nan)
    _, hit_reflected = ref.cast(camera, samples, mirrored_eye, targets, triangles,
                                (1.0, np.inf), through_plane_y=0.0)
    behind = np.where((hit_reflected >= 0)[..., None], colors[hit_reflected], clear)
    rgb = np.where((hit_fig >= 0)[..., None], colors[hit_fig], clear)
    blended = FLOOR_RGBA[3] * FLOOR_RGBA[:3] + (1.0 - FLOOR_RGBA[3]) * behind
    rgb = np.where((floor_visible & ~((hit_fig >= 0) & (t_fig < t_floor)))[..., None],
                   blended, rgb)
    grid = np.concatenate([rgb, np.ones(rgb.shape[:-1] + (1,))], axis=-1)
    return ref.resolve(grid, samples)


def _mirror_without_stencil(ctx: sp.Context) -> None:
    """The listing less its stencil test: the reflected figure is not clipped to the
    floor (the lecture's warning for oblique views)."""
    ctx.enable(sp.DEPTH_TEST)
    ctx.push_matrix()
    ctx.scale(1.0, -1.0, 1.0)
    mirror.drawNinja(ctx)
    ctx.pop_matrix()
    ctx.enable(sp.BLEND)
    ctx.blend_func(sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA)
    ctx.color(*FLOOR_RGBA)
    mirror.drawFloor(ctx)
    ctx.disable(sp.BLEND)
    mirror.drawNinja(ctx)


def make_planar_mirror(size) -> Setup:
    def run_with(draw, k=1, samples=1):
        ctx = sp.Context(size[0] * k, size[1] * k, samples=samples)

        def run():
            mirror.set_up_view(ctx)
            ctx.disable(sp.LIGHTING)
            draw(ctx)
            image = read_image(ctx)
            return [downsample(image, k) if k > 1 else image]
        return run
    variants = [
        Variant("listing (stencil)", run_with(mirror.mirror)),
        Variant("listing, front faces culled in the mirrored pass",
                run_with(lambda ctx: mirror.mirror(ctx, culling=True))),
        Variant("no stencil test", run_with(_mirror_without_stencil),
                "the reflection shows outside the floor"),
        Variant("listing, 4x supersampled", run_with(mirror.mirror, k=2)),
        Variant("listing, 4x multisampled", run_with(mirror.mirror, samples=4),
                "stencil per sample: the reflection ends on the floor's samples"),
    ]
    reference = mirror_reference(size)
    return Setup([reference], np.ones(reference.shape[:2], bool), variants)
