"""Bump mapping (lecture section 2): a bump-mapped wall lit by a near point light, scored
against the height field's exact normal and light vector per ray; measured are the
normalization cube map's size against an exact normalize, and lighting baked into a
texture against lighting per frame."""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache

import numpy as np

import softpipe as sp
from softpipe.lecture.baking import bake
from softpipe.programs.bump import bump_program
from softpipe.programs.decal import DECAL
from softpipe.shapes import wall
from softpipe.textures import Texture2D, normalization_cube_map
from softpipe.textures.normal_maps import normal_map_from_offsets

from .. import references as ref
from .common import Image, Setup, Variant, camera_state, covered_wholly, read_image, reference_check

BUMP_AMPLITUDE, BUMP_FREQUENCY = 0.04, 2.0
BUMP_LIGHT = np.array([0.4, 0.5, 0.6])
BUMP_TEXELS = 256
BUMP_REFERENCE_BOUND = 0.015
"""The bump-mapped wall's 16-ray reference against 64 rays, at 64 x 64 and more
(measured 0.0101 at 64 x 64, 0.0068 at 128, 0.0044 at 256: the wall's outline)."""


def bump_camera(size) -> ref.Camera:
    return ref.Camera((0.5, 0.3, 2.4), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 50.0, *size)


def bump_slopes(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(dh/dx, dh/dy) of the wall's height h = A sin(2 pi f x) sin(2 pi f y)."""
    w = 2.0 * np.pi * BUMP_FREQUENCY
    a = BUMP_AMPLITUDE * w
    return (a * np.cos(w * x) * np.sin(w * y), a * np.sin(w * x) * np.cos(w * y))


def bump_reference(size, samples: int = ref.DEFAULT_SAMPLES) -> Image:
    """The wall z = 0, ``|x|, |y| <= 1``, lit as C8E2f: ``clamp(n . L, 0, 1)`` with the exact
    normal ``normalize(-dh/dx, -dh/dy, 1)`` and ``L = normalize(light - p)`` per ray."""
    points, hit = ref.plane_hits(bump_camera(size), samples, (0, 0, 0), (0, 0, 1))
    hit &= (np.abs(points[..., 0]) <= 1.0) & (np.abs(points[..., 1]) <= 1.0)
    hx, hy = bump_slopes(points[..., 0], points[..., 1])
    n = np.stack([-hx, -hy, np.ones_like(hx)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    light = BUMP_LIGHT - points
    light /= np.linalg.norm(light, axis=-1, keepdims=True)
    value = np.where(hit, np.clip(np.sum(n * light, axis=-1), 0.0, 1.0), 0.0)
    grid = np.stack([value, value, value, hit.astype(float)], axis=-1)
    return ref.resolve(grid, samples)


@lru_cache(maxsize=1)
def _normal_map() -> Texture2D:
    """The height field's exact normals at the texel centres (s, t) -> (x, y) = 2 (s, t) - 1."""
    centres = (np.arange(BUMP_TEXELS) + 0.5) / BUMP_TEXELS * 2.0 - 1.0
    x, y = np.meshgrid(centres, centres)
    hx, hy = bump_slopes(x, y)
    return normal_map_from_offsets(-hx, -hy, min_filter=sp.LINEAR_MIPMAP_LINEAR)


def _wall_run(size, program, textures) -> Callable[[], list[Image]]:
    mesh = wall(1.0)
    ctx = sp.Context(*size)
    camera_state(ctx, bump_camera(size), 0.1, 10.0)
    uniforms = {"lightPosition": BUMP_LIGHT}

    def run():
        ctx.clear(sp.COLOR_BUFFER_BIT)
        ctx.draw(mesh, program, uniforms=uniforms, textures=textures)
        return [read_image(ctx)]
    return run


def _bump_run(size, cube_size: int | None):
    if cube_size is None:
        return _wall_run(size, bump_program("exact"), {"normalMap": _normal_map()})
    return _wall_run(size, bump_program("cube"), {
        "normalMap": _normal_map(), "normalizeCube": normalization_cube_map(cube_size)})


def _bump_setup(size, variants, check=False) -> Setup:
    reference = bump_reference(size)
    return Setup([reference], covered_wholly(reference), variants,
                 check=reference_check(lambda k: bump_reference(size, k), BUMP_REFERENCE_BOUND)
                 if check else None)


def make_normalization(size) -> Setup:
    variants = [Variant(f"normalization cube map {n}", _bump_run(size, n))
                for n in (16, 32, 64, 128, 256, 512)]
    variants.append(Variant("exact normalize", _bump_run(size, None)))
    return _bump_setup(size, variants, check=True)


def make_baking(size) -> Setup:
    variants = [Variant("per frame, exact normalize", _bump_run(size, None)),
                Variant("per frame, normalization cube map 64", _bump_run(size, 64))]
    for texels in (64, 256, 1024):
        baked = bake(wall(1.0), bump_program("exact"), texels,
                     uniforms={"lightPosition": BUMP_LIGHT},
                     textures={"normalMap": _normal_map()})
        variants.append(Variant(f"baked {texels} x {texels}, LINEAR",
                                _wall_run(size, DECAL, {"decalMap": baked}),
                                "baked once (not timed); valid while the light stays"))
    return _bump_setup(size, variants)
