"""Environment mapping (lecture section 1: 1a sphere map, 1b cube map, 1c lat-long map):
the mirror sphere in the analytic environment, scored against a ray-traced sphere with
exact reflection; measured are reflection vectors per vertex against per fragment, the
three kinds of map, the cube map's resolution and supersampling."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

import softpipe as sp
from softpipe.programs.reflection import reflection_program
from softpipe.textures import Texture2D, latlong_directions, latlong_texture, sphere_map_directions

from .. import references as ref
from ..metrics import image_errors
from .common import (
    Image,
    Setup,
    Variant,
    coverage_mask,
    covered_wholly,
    cube_map,
    environment_rgb,
    reference_check,
    sphere_camera,
    sphere_run,
    sphere_setup,
    white_texture,
)


@lru_cache(maxsize=4)
def latlong_map(width: int) -> Texture2D:
    """The environment as a ``width`` x ``width / 2`` lat-long map (texel centres)."""
    return latlong_texture(environment_rgb(latlong_directions(width, width // 2)))


def sphere_map(size: int, camera: ref.Camera) -> Texture2D:
    """The environment as the sphere map for ``camera``'s view: the texel direction d
    of map space stands for B^T d in the world, B = rows (h, u, f), f toward the viewer."""
    f, s, u = camera.basis()
    basis = np.stack([s, u, -f])
    directions = sphere_map_directions(size) @ basis
    return Texture2D(environment_rgb(directions), wrap_s=sp.CLAMP_TO_EDGE,
                     wrap_t=sp.CLAMP_TO_EDGE)


def _reflection(size, environment="cube", texture=None, per_fragment=True, rings=48, k=1,
                vertex_indices=False, samples=1):
    program = reflection_program(environment, per_fragment=per_fragment,
                                 vertex_indices=vertex_indices)
    textures = {"decalMap": white_texture(), "environmentMap": texture or cube_map(512)}
    return sphere_run(size, program, textures, {"reflectivity": 1.0}, rings, k, samples)


@lru_cache(maxsize=8)
def _mirror_sphere_reference(size: tuple[int, int], samples: int) -> Image:
    return ref.sphere_image(sphere_camera(size), ref.mirror_shade, samples=samples)


def mirror_reference_check(size: tuple[int, int]) -> dict[str, object]:
    """The mirror sphere's reference against 64 rays per pixel (:func:`reference_check`)
    and against its geometry in float32."""
    check = reference_check(lambda samples: _mirror_sphere_reference(size, samples),
                            MIRROR_REFERENCE_BOUND)
    usual = _mirror_sphere_reference(size, ref.DEFAULT_SAMPLES)
    single = ref.sphere_image(sphere_camera(size), ref.mirror_shade, dtype=np.float32)
    check["float32_rmse"] = image_errors(usual, single, coverage_mask(usual))["rmse"]
    return check


MIRROR_REFERENCE_BOUND = 0.015
"""The stated bound: at 64 x 64 and more, the 16-ray mirror-sphere reference is within
this RMSE of the 64-ray one over every pixel the sphere touches (measured 0.013 at 64 x 64,
0.0086 at 128, 0.0061 at 256; the residue is at the rim, where the sphere squeezes the
environment's far side into a pixel)."""


def _mirror_setup(size, variants, check=False, edges=False) -> Setup:
    """The mirror sphere's 16-ray reference (see :func:`~.common.sphere_setup`), with
    ``check`` also against its second computation."""
    return sphere_setup(_mirror_sphere_reference(size, ref.DEFAULT_SAMPLES), variants,
                        check=mirror_reference_check(size) if check else None, edges=edges)


def make_reflection_vectors(size) -> Setup:
    variants = [Variant(f"R per {'fragment' if pf else 'vertex'}, {2 * r * r:,} triangles",
                        _reflection(size, per_fragment=pf, rings=r))
                for r in (12, 24, 48) for pf in (False, True)]
    return _mirror_setup(size, variants, check=True)


def make_environment_kinds(size) -> Setup:
    camera = sphere_camera(size)
    sphere = sphere_map(512, camera)
    variants = [
        Variant("cube map 256, seamless", _reflection(size, "cube", cube_map(256))),
        Variant("cube map 256, not seamless", _reflection(size, "cube", cube_map(256, False))),
        Variant("lat-long 1024 x 512", _reflection(size, "latlong", latlong_map(1024))),
        Variant("lat-long, (u, v) per vertex",
                _reflection(size, "latlong", latlong_map(1024), per_fragment=False,
                            vertex_indices=True)),
        Variant("sphere map 512", _reflection(size, "spheremap", sphere)),
        Variant("sphere map, (s, t) per vertex",
                _reflection(size, "spheremap", sphere, per_fragment=False,
                            vertex_indices=True)),
    ]
    return _mirror_setup(size, variants)


def make_envmap_resolution(size) -> Setup:
    variants = [Variant(f"cube map {n}", _reflection(size, "cube", cube_map(n)))
                for n in (32, 64, 128, 256, 512, 1024)]
    return _mirror_setup(size, variants)


def make_supersampling(size) -> Setup:
    """Supersampling (k x k the pixels, box-filtered: the program runs k^2 times per
    pixel) beside multisampling (GL_MULTISAMPLE: coverage and depth per sample, the
    program once per pixel and triangle, the resolve averages)."""
    variants = [Variant(f"{k * k}x supersampled ({k * size[0]} x {k * size[1]}, box filter)"
                        if k > 1 else "1 sample per pixel", _reflection(size, k=k))
                for k in (1, 2, 4)]
    variants += [Variant(f"{n}x multisampled", _reflection(size, samples=n),
                         "shaded once per pixel: the silhouette is smoothed, not the texture")
                 for n in (4, 8, 16)]
    return _mirror_setup(size, variants, edges=True)


def make_multisampling(size) -> Setup:
    """Multisampling scored where it acts: the silhouette, the pixels the sphere covers
    in part (16 reference rays, not all of them hitting); supersampling beside it. The
    sphere has 20,000 triangles, so that its outline is round to a small part of a pixel
    (48 rings leave about 0.06 px, which no sampling removes)."""
    variants = [Variant("1 sample per pixel" if n == 1 else f"{n}x multisampled",
                        _reflection(size, rings=100, samples=n)) for n in (1, 2, 4, 8, 16)]
    variants += [Variant(f"{k * k}x supersampled (box filter)", _reflection(size, rings=100, k=k))
                 for k in (2, 4)]
    reference = _mirror_sphere_reference(size, ref.DEFAULT_SAMPLES)
    return Setup([reference], coverage_mask(reference) & ~covered_wholly(reference),
                 variants)
