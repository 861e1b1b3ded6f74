"""Texture filtering (docs/textures.md, not one of the lecture's numbered sections): a
receding plane with a band-limited texture, scored against the texture's signal averaged
exactly over each sub-pixel's footprint; measured are NEAREST, LINEAR and the mipmapped
minification filters."""

from __future__ import annotations

import numpy as np

import softpipe as sp
from softpipe.programs.decal import DECAL
from softpipe.textures import Texture2D

from .. import references as ref
from .common import Image, Setup, Variant, camera_state, covered_wholly, read_image, reference_check

PLANE_WAVES = np.array([
    # channel, amplitude, k_u, k_v (cycles per repeat), phase, unused
    [0, 0.20, 8, 0, 0.0, 0], [0, 0.15, 5, 13, 1.0, 0],
    [1, 0.20, 0, 8, 0.5, 0], [1, 0.15, 12, -7, 2.0, 0],
    [2, 0.20, 6, 6, 1.5, 0], [2, 0.15, -17, 3, 0.3, 0],
])
"""The plane's texture: 0.5 plus these plane waves per channel (a band-limited signal;
its 128 x 128 texture holds at least 7 texels per period)."""
PLANE_TEXELS = 128
PLANE_REFERENCE_BOUND = 0.015
"""The receding plane's 16-ray reference against 64 rays, at 64 x 64 and more (measured
0.0097 at 64 x 64, 0.0012 at 128, 0.0007 at 256: the far end, where a sub-pixel's
footprint is least affine)."""


def plane_camera(size) -> ref.Camera:
    return ref.Camera((0.0, 0.2, 0.0), (0.0, -0.4, -4.0), (0.0, 1.0, 0.0), 60.0, *size)


def _plane_uv(points: np.ndarray) -> np.ndarray:
    return points[..., [0, 2]] * np.array([0.5, -0.5])


def _plane_in_bounds(points: np.ndarray) -> np.ndarray:
    return (np.abs(points[..., 0]) <= 20.0) & (points[..., 2] <= -0.5) & (points[..., 2] >= -40.0)


def plane_reference(size, samples: int = ref.DEFAULT_SAMPLES) -> Image:
    """The receding plane y = -1 (``|x| <= 20``, -40 <= z <= -0.5), its texture's signal
    averaged exactly over each sub-pixel's footprint (:func:`~.references.box_filtered_waves`)."""
    camera = plane_camera(size)
    points, uv, e_x, e_y, hit = ref.plane_footprints(camera, samples, (0, -1, 0), (0, 1, 0),
                                                     _plane_uv)
    hit &= _plane_in_bounds(points)
    rgb = ref.box_filtered_waves(uv, e_x, e_y, PLANE_WAVES)
    grid = np.concatenate([np.where(hit[..., None], rgb, 0.0), hit[..., None]], axis=-1)
    return ref.resolve(grid, samples)


def _plane_texture(min_filter: int, mag_filter: int) -> Texture2D:
    centres = (np.arange(PLANE_TEXELS) + 0.5) / PLANE_TEXELS
    s, t = np.meshgrid(centres, centres)
    uv = np.stack([s, t], axis=-1)
    zero = np.zeros_like(uv)
    texels = ref.box_filtered_waves(uv, zero, zero, PLANE_WAVES)
    return Texture2D(texels.astype(np.float32), min_filter=min_filter, mag_filter=mag_filter)


def make_sampling(size) -> Setup:
    positions = np.array([[-20, -1, -0.5], [20, -1, -0.5], [20, -1, -40], [-20, -1, -40]], float)
    plane = sp.Mesh(positions, np.array([[0, 1, 2], [0, 2, 3]]), texcoords=_plane_uv(positions))
    camera = plane_camera(size)

    def run_with(texture):
        ctx = sp.Context(*size)
        camera_state(ctx, camera, 0.1, 100.0)

        def run():
            ctx.clear(sp.COLOR_BUFFER_BIT)
            ctx.draw(plane, DECAL, textures={"decalMap": texture})
            return [read_image(ctx)]
        return run
    filters = [("NEAREST", sp.NEAREST, sp.NEAREST), ("LINEAR", sp.LINEAR, sp.LINEAR),
               ("NEAREST_MIPMAP_NEAREST", sp.NEAREST_MIPMAP_NEAREST, sp.NEAREST),
               ("LINEAR_MIPMAP_NEAREST", sp.LINEAR_MIPMAP_NEAREST, sp.LINEAR),
               ("LINEAR_MIPMAP_LINEAR (trilinear)", sp.LINEAR_MIPMAP_LINEAR, sp.LINEAR)]
    variants = [Variant(name, run_with(_plane_texture(minf, magf)))
                for name, minf, magf in filters]
    reference = plane_reference(size)
    return Setup([reference], covered_wholly(reference), variants,
                 check=reference_check(lambda k: plane_reference(size, k), PLANE_REFERENCE_BOUND))
