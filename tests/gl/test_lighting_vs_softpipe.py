"""Fixed-function lighting: softpipe's NumPy lighting against the twin's GLSL, one scene
drawn by both. Coverage is compared through the stencil buffer (each drawn pixel set to
1), colours where both drew."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import softpipe as sp
from tests.conftest import ALL_BUFFERS, set_camera

from .twin_helpers import both

SIZE = 256


def lit_sphere(ctx: sp.Context, variant: str) -> None:
    """An icosphere under a directional LIGHT0 and a positional, attenuated LIGHT1, a
    specular material of shininess 20, seen through a perspective camera."""
    ctx.clear(ALL_BUFFERS)
    ctx.enable(sp.DEPTH_TEST)
    ctx.enable(sp.STENCIL_TEST)
    ctx.stencil_func(sp.ALWAYS, 1, 0xFF)
    ctx.stencil_op(sp.KEEP, sp.KEEP, sp.REPLACE)
    set_camera(ctx, (0.0, 0.5, 4.0), 40.0, near=1.0, far=10.0)
    ctx.enable(sp.LIGHTING)
    ctx.enable(sp.LIGHT0)
    ctx.enable(sp.LIGHT1)
    ctx.light(sp.LIGHT0, sp.POSITION, (1.0, 1.0, 1.0, 0.0))
    ctx.light(sp.LIGHT1, sp.POSITION, (-2.0, 0.5, 2.0, 1.0))
    ctx.light(sp.LIGHT1, sp.AMBIENT, (0.05, 0.05, 0.1, 1.0))
    ctx.light(sp.LIGHT1, sp.DIFFUSE, (0.6, 0.5, 0.9, 1.0))
    ctx.light(sp.LIGHT1, sp.SPECULAR, (1.0, 1.0, 1.0, 1.0))
    ctx.light(sp.LIGHT1, sp.CONSTANT_ATTENUATION, 0.5)
    ctx.light(sp.LIGHT1, sp.LINEAR_ATTENUATION, 0.2)
    ctx.light(sp.LIGHT1, sp.QUADRATIC_ATTENUATION, 0.1)
    ctx.material(sp.FRONT_AND_BACK, sp.DIFFUSE, (0.7, 0.3, 0.2, 1.0))
    ctx.material(sp.FRONT_AND_BACK, sp.SPECULAR, (0.8, 0.8, 0.8, 1.0))
    ctx.material(sp.FRONT_AND_BACK, sp.SHININESS, 20.0)
    sphere = trimesh.creation.icosphere(subdivisions=4)
    if variant == "spot, colour material, normalize":
        ctx.light(sp.LIGHT1, sp.SPOT_DIRECTION, (2.0, -0.5, -2.0))
        ctx.light(sp.LIGHT1, sp.SPOT_CUTOFF, 15.0)
        ctx.light(sp.LIGHT1, sp.SPOT_EXPONENT, 8.0)
        ctx.light(sp.LIGHT0, sp.DIFFUSE, (0.4, 0.4, 0.4, 1.0))
        ctx.light_model(sp.LIGHT_MODEL_AMBIENT, (0.3, 0.2, 0.1, 1.0))
        ctx.material(sp.FRONT_AND_BACK, sp.EMISSION, (0.05, 0.0, 0.1, 1.0))
        ctx.enable(sp.COLOR_MATERIAL)
        ctx.enable(sp.NORMALIZE)
        ctx.scale(1.3, 0.9, 1.1)                  # normals no longer unit length
        sphere.visual.vertex_colors = np.column_stack([
            (sphere.vertices + 1.0) / 2.0, np.full(len(sphere.vertices), 0.8)])
    ctx.draw(sphere)


@pytest.mark.parametrize("variant", ["directional and attenuated positional",
                                     "spot, colour material, normalize"])
def test_lit_sphere_matches_softpipe(variant):
    ref, twin = both(SIZE, SIZE)
    for ctx in (ref, twin):
        lit_sphere(ctx, variant)
    covered_ref, covered_gl = ref.read_stencil() == 1, twin.read_stencil() == 1
    silhouette = int(covered_gl.sum())
    differing = int((covered_ref != covered_gl).sum())
    print(f"{variant}: {silhouette} pixels covered, {differing} differ in coverage")
    assert silhouette > 0.3 * SIZE * SIZE
    assert differing < 0.005 * silhouette
    both_drew = covered_ref & covered_gl
    difference = np.abs(ref.read_pixels().astype(int) - twin.read_pixels())[both_drew]
    print(f"{variant}: largest channel difference {difference.max(axis=0)} (of 255), "
          f"{int((difference.max(axis=1) > 0).sum())} pixels not identical")
    assert difference.max() <= 2
    # Depth differs by the depth slope times softpipe's vertex snapping (see
    # test_twin.test_viewport_and_depth_range_match_softpipe): ~5e-5 at the silhouette.
    depth_difference = np.abs(ref.read_depth() - twin.read_depth())[both_drew]
    print(f"{variant}: depth differs by at most {depth_difference.max():.2g}, "
          f"median {np.median(depth_difference):.2g}")
    assert depth_difference.max() < 1e-4
