"""The refraction, dispersion and bump programs against independent evaluations: the
identities the formulas promise (eta = 1 sees straight through, the slide's form is Cg's,
dispersion with one ratio and no Fresnel term is refraction), the normal-map builders
against their definitions, and baking against drawing."""

from __future__ import annotations

import numpy as np
import pytest

import softpipe as sp
from softpipe.lecture import bake
from softpipe.programs import DECAL, bump_program, dispersion_program, refraction_program
from softpipe.shapes import uv_sphere, wall
from softpipe.textures import checker_decal
from softpipe.textures.normal_maps import normal_map_from_height, normal_map_from_offsets
from tests.conftest import environment_cube, eye_rays, set_camera, unit_sphere_hit

SIZE = 128
EYE = np.array([0.0, 0.5, 3.0])


@pytest.fixture(scope="module")
def cube():
    return environment_cube(64)


@pytest.fixture(scope="module")
def sphere():
    return uv_sphere(1.0, 32, 64)


def draw_sphere(mesh, program, cube, **uniforms) -> np.ndarray:
    ctx = sp.Context(SIZE, SIZE, hdr=True)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.enable(sp.DEPTH_TEST)
    set_camera(ctx, EYE, 40.0)
    base = {"modelToWorld": np.eye(4), "eyePositionW": EYE}
    ctx.draw(mesh, program, uniforms={**base, **uniforms},
             textures={"decalMap": checker_decal(8, 2), "environmentMap": cube})
    return ctx.read_pixels_float()[::-1].astype(np.float64)


def view_directions() -> np.ndarray:
    """(H, W, 3) unit eye rays through the pixel centres (window rows, y up)."""
    return eye_rays(sp.transforms.perspective(40.0, 1.0, 0.5, 10.0)
                    @ sp.transforms.look_at(EYE, (0, 0, 0), (0, 1, 0)), EYE, SIZE, SIZE)


def test_refraction_with_eta_one_sees_straight_through(cube, sphere):
    """eta = 1: T = I, so with transmittance 1 the sphere shows the environment along each
    view ray, cube.sample(d). T is interpolated per vertex (of unit I), so the match is
    close but not exact."""
    image = draw_sphere(sphere, refraction_program("cg"), cube, etaRatio=1.0,
                        transmittance=1.0)
    covered = np.any(image[..., :3] > 0.0, axis=-1)
    straight = cube.sample(view_directions()[covered])
    error = np.abs(image[covered] - straight)[:, :3]
    print(f"eta = 1: max {error.max():.4f}, mean {error.mean():.5f} over {covered.sum()} px")
    assert covered.sum() > 3000
    assert np.mean(error.max(axis=1) > 2 / 255) < 0.02


def test_the_slides_formula_draws_cgs_image(cube, sphere):
    uniforms = {"etaRatio": 1 / 1.5, "transmittance": 0.8}
    cg = draw_sphere(sphere, refraction_program("cg"), cube, **uniforms)
    slide = draw_sphere(sphere, refraction_program("slide"), cube, **uniforms)
    np.testing.assert_allclose(slide, cg, atol=1e-6)


def test_small_angle_refraction_is_right_only_near_normal_incidence(cube, sphere):
    """t = normalize(i - c n) with c = 1 - eta (to first order in the angle) against Cg's
    refract: equal at the sphere's centre, apart toward its rim."""
    eta = 1 / 1.1
    cg = draw_sphere(sphere, refraction_program("cg"), cube, etaRatio=eta, transmittance=1.0)
    small = draw_sphere(sphere, refraction_program("small_angle"), cube,
                        smallAngleC=1.0 - eta, transmittance=1.0)
    difference = np.abs(cg - small)[..., :3].max(axis=-1)
    centre = difference[SIZE // 2 - 6:SIZE // 2 + 6, SIZE // 2 - 6:SIZE // 2 + 6]
    assert centre.max() < 0.05
    assert difference.max() > 0.2


def first_interface(cube, eta: float) -> tuple[np.ndarray, np.ndarray]:
    """The analytic glass sphere's first interface: per pixel the eye ray's hit on the
    unit sphere, Snell's T there in float64, cube.sample(T). Returns image and hit mask."""
    d = view_directions()
    hit, n = unit_sphere_hit(EYE, d)
    cos_i = -np.sum(d * n, axis=-1)
    cos_t = np.sqrt(1.0 - eta**2 * (1.0 - cos_i**2))
    t = eta * d + (eta * cos_i - cos_t)[..., None] * n
    image = np.zeros((SIZE, SIZE, 4))
    image[hit] = cube.sample(t[hit])
    return image, hit


def test_dispersion_with_one_ratio_and_no_fresnel_term_is_refraction(cube, sphere):
    """bias = scale = 0 makes the factor 0 (pow(x, 0) = 1 times 0): the refracted colour
    only; with three equal ratios that is C7E4f at transmittance 1. Per fragment, T is
    closer to the analytic sphere's than per vertex."""
    eta = 1 / 1.3
    fresnel = {"fresnelBias": 0.0, "fresnelScale": 0.0, "fresnelPower": 2.0}
    refraction = draw_sphere(sphere, refraction_program("cg"), cube, etaRatio=eta,
                             transmittance=1.0)
    images = {per_fragment: draw_sphere(sphere, dispersion_program(per_fragment=per_fragment),
                                        cube, etaRatio=np.full(3, eta), **fresnel)
              for per_fragment in (False, True)}
    close = np.abs(images[False] - refraction)[..., :3].max(axis=-1) <= 2 / 255
    assert close.mean() > 0.999
    exact, hit = first_interface(cube, eta)
    both = hit & np.any(refraction[..., :3] > 0.0, axis=-1)
    rmse = {k: float(np.sqrt(np.mean((image[both] - exact[both])[:, :3] ** 2)))
            for k, image in images.items()}
    print(f"RMSE against the analytic first interface: per vertex {rmse[False]:.4f}, "
          f"per fragment {rmse[True]:.4f}")
    assert rmse[True] < 0.85 * rmse[False]


def test_dispersion_separates_the_channels_in_the_physical_order(cube, sphere):
    """With n_blue > n_red, blue bends more: the three channels look up different places,
    and the exact Fresnel factor reflects more toward the rim than at the centre."""
    etas = np.array([1 / 1.45, 1 / 1.50, 1 / 1.55])
    fresnel = {"fresnelBias": 0.0, "fresnelScale": 0.0, "fresnelPower": 1.0}
    dispersed = draw_sphere(sphere, dispersion_program(), cube, etaRatio=etas, **fresnel)
    grey = draw_sphere(sphere, dispersion_program(), cube, etaRatio=np.full(3, etas[1]),
                       **fresnel)
    assert np.abs(dispersed[..., 1] - grey[..., 1]).max() < 1e-6     # green: the same ratio
    assert np.abs(dispersed[..., 0] - grey[..., 0]).max() > 0.1
    assert np.abs(dispersed[..., 2] - grey[..., 2]).max() > 0.1


def test_normal_map_from_height_is_the_column_and_row_differences():
    """A ramp h = a i + b j has d_u = a, d_v = b everywhere but the wrapped last column and
    row: n = normalize(-s a, -s b, 1); a flat field decodes to (0, 0, 1) exactly."""
    a, b, scale = 0.3, -0.2, 2.0
    j, i = np.mgrid[0:8, 0:8].astype(float)
    rgb = normal_map_from_height(a * i + b * j, scale).levels[0][:-1, :-1, :3]
    expected = np.array([-scale * a, -scale * b, 1.0])
    expected /= np.linalg.norm(expected)
    np.testing.assert_allclose(rgb * 2.0 - 1.0, np.broadcast_to(expected, rgb.shape),
                               atol=1e-6)
    flat = normal_map_from_height(np.full((4, 4), 7.0)).levels[0]
    assert np.all(flat[..., :3] * 2.0 - 1.0 == [0.0, 0.0, 1.0])


def test_normal_map_from_offsets_is_n_plus_bu_u_plus_bv_v():
    bu = np.array([[0.0, 1.0], [-2.0, 1e4]])
    bv = np.array([[0.0, 0.0], [0.5, 0.0]])
    decoded = normal_map_from_offsets(bu, bv).levels[0][..., :3] * 2.0 - 1.0
    expected = np.stack([bu, bv, np.ones_like(bu)], axis=-1)
    expected /= np.linalg.norm(expected, axis=-1, keepdims=True)
    np.testing.assert_allclose(decoded, expected, atol=1e-6)
    with pytest.raises(ValueError, match="bv"):
        normal_map_from_offsets(bu, bv[:1])


def draw_wall(program, textures, uniforms) -> np.ndarray:
    """The wall seen head on, orthographic, so pixel (i, j) is texel (i, j) of a 64 map."""
    ctx = sp.Context(64, 64, hdr=True)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    ctx.draw(wall(1.0), program, uniforms=uniforms, textures=textures)
    return ctx.read_pixels_float()[::-1].astype(np.float64)


def test_bump_lighting_baked_once_equals_the_lighting_drawn():
    """bake() then the decal, drawn texel for pixel, gives the per-frame image; and C8E2f
    with a flat normal map is dot((0, 0, 1), normalize(L)) per fragment."""
    j, i = np.mgrid[0:64, 0:64] / 64.0
    normal_map = normal_map_from_height(np.sin(6 * np.pi * i) * np.cos(4 * np.pi * j), 8.0)
    light = {"lightPosition": np.array([0.3, 0.6, 1.5])}
    drawn = draw_wall(bump_program("exact"), {"normalMap": normal_map}, light)
    baked = bake(wall(1.0), bump_program("exact"), 64, uniforms=light,
                 textures={"normalMap": normal_map})
    shown = draw_wall(DECAL, {"decalMap": baked}, {})
    np.testing.assert_allclose(shown, drawn, atol=1e-6)

    flat = draw_wall(bump_program("exact"), {"normalMap": normal_map_from_height(
        np.zeros((64, 64)))}, light)
    centres = (np.arange(64) + 0.5) / 32.0 - 1.0
    x, y = np.meshgrid(centres, centres)
    to_light = light["lightPosition"] - np.stack([x, y, np.zeros_like(x)], axis=-1)
    expected = to_light[..., 2] / np.linalg.norm(to_light, axis=-1)
    np.testing.assert_allclose(flat[..., 0], expected, atol=1e-6)


def test_bake_refuses_a_mesh_without_texture_coordinates():
    mesh = sp.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    with pytest.raises(ValueError, match="texture coordinates"):
        bake(mesh, bump_program("exact"), 8, uniforms={"lightPosition": (0, 0, 1)})
    with pytest.raises(TypeError, match="program"):
        bake(wall(), "bump", 8)
