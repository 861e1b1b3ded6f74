"""Texture storage and sampling against GL's formulas (GL 4.6 sections 8.13-8.15),
written out here independently in NumPy; GL itself is compared in
tests/gl/test_textures_vs_gl.py."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import softpipe as sp
from softpipe.pipeline.draw import bind_textures
from softpipe.textures import (
    CubeMap,
    Texture2D,
    cube_direction,
    cube_face,
    latlong_coords,
    latlong_texture,
    sphere_map_coords,
    sphere_map_normal,
    texture_2d,
    texture_cube,
)

RNG = np.random.default_rng(0)


def gl_wrap(i: np.ndarray, size: int, mode: int) -> np.ndarray:
    """GL 4.6 table 8.20, on integer texel indices."""
    if mode == sp.REPEAT:
        return np.mod(i, size)
    if mode == sp.CLAMP_TO_EDGE:
        return np.clip(i, 0, size - 1)
    m = np.mod(i, 2 * size) - size
    return (size - 1) - np.where(m >= 0, m, -(1 + m))


def gl_nearest(image, st, wrap):
    h, w = image.shape[:2]
    i = gl_wrap(np.floor(st[:, 0] * w).astype(int), w, wrap)
    j = gl_wrap(np.floor(st[:, 1] * h).astype(int), h, wrap)
    return image[j, i]


def gl_linear(image, st, wrap):
    h, w = image.shape[:2]
    u, v = st[:, 0] * w - 0.5, st[:, 1] * h - 0.5
    i0, j0 = np.floor(u).astype(int), np.floor(v).astype(int)
    a, b = (u - i0)[:, None], (v - j0)[:, None]
    i1, j1 = gl_wrap(i0 + 1, w, wrap), gl_wrap(j0 + 1, h, wrap)
    i0, j0 = gl_wrap(i0, w, wrap), gl_wrap(j0, h, wrap)
    return ((1 - a) * (1 - b) * image[j0, i0] + a * (1 - b) * image[j0, i1]
            + (1 - a) * b * image[j1, i0] + a * b * image[j1, i1])


# -- storage --------------------------------------------------------------------------

def test_channels_expand_as_gl_red_rg_rgb_and_uint8_is_unorm():
    gray = Texture2D(np.full((2, 3), 51, dtype=np.uint8))
    assert gray.levels[0].dtype == np.float32 and gray.levels[0].shape == (2, 3, 4)
    np.testing.assert_allclose(gray.levels[0][0, 0], (0.2, 0, 0, 1))
    np.testing.assert_array_equal(Texture2D(np.full((1, 1, 2), 0.5)).levels[0][0, 0],
                                  (0.5, 0.5, 0, 1))
    np.testing.assert_array_equal(Texture2D(np.full((1, 1, 3), 0.5)).levels[0][0, 0],
                                  (0.5, 0.5, 0.5, 1))
    np.testing.assert_array_equal(Texture2D(np.full((1, 1, 4), 0.5)).levels[0][0, 0],
                                  (0.5,) * 4)


def test_row_zero_is_t_zero():
    image = np.zeros((4, 1), dtype=np.float32)
    image[0] = 1.0
    texture = Texture2D(image, min_filter=sp.NEAREST, mag_filter=sp.NEAREST)
    assert texture.sample([[0.5, 0.1], [0.5, 0.9]])[:, 0].tolist() == [1.0, 0.0]


def test_a_texture_is_stored_once_and_draws_copy_nothing():
    image = RNG.random((8, 8, 4), dtype=np.float32)
    texture = Texture2D(image)
    texels, levels, params = texture.sampler()
    assert len(texture.levels) == 1 and texels.shape == (64, 4)
    assert np.shares_memory(texels, texture.levels[0])
    assert texture.sampler()[0] is texels                      # the same store every time
    fragment = sp.fragment_program(textures=("tex",))(lambda tex: (0.0, 0.0, 0.0, 1.0))
    passed = bind_textures(fragment, {"tex": texture})[0]
    assert all(a is b for a, b in zip(passed, texture.sampler(), strict=True))
    cube = CubeMap(RNG.random((6, 4, 4, 4), dtype=np.float32))
    assert np.shares_memory(cube.sampler()[0], cube.faces)
    assert cube.sampler()[0].size == cube.faces.size


def test_mip_chain_only_for_a_mipmapped_filter():
    image = RNG.random((3, 5, 4), dtype=np.float32)
    for flt in (sp.NEAREST, sp.LINEAR):
        assert len(Texture2D(image, min_filter=flt).levels) == 1
    texture = Texture2D(image, min_filter=sp.NEAREST_MIPMAP_LINEAR)
    assert texture._packed is None                       # built on first use, not before
    assert [level.shape[:2] for level in texture.levels] == [(3, 5), (1, 2), (1, 1)]
    texels = texture.sampler()[0]
    assert texels.shape == (15 + 2 + 1, 4)
    assert all(np.shares_memory(level, texels) for level in texture.levels)
    level1 = texture.levels[1]
    np.testing.assert_allclose(level1[0, 1], image[0:2, 2:4].mean(axis=(0, 1)), rtol=1e-6)
    np.testing.assert_allclose(texture.levels[2][0, 0], level1[0, :].mean(axis=0), rtol=1e-6)
    cube = CubeMap(RNG.random((6, 8, 8, 4), dtype=np.float32), min_filter=sp.LINEAR_MIPMAP_NEAREST)
    assert [level.shape for level in cube.levels] == [(6, 8, 8, 4), (6, 4, 4, 4), (6, 2, 2, 4),
                                                      (6, 1, 1, 4)]


# -- 2D filtering -----------------------------------------------------------------------

@pytest.mark.parametrize("wrap", [sp.REPEAT, sp.CLAMP_TO_EDGE, sp.MIRRORED_REPEAT])
def test_nearest_and_linear_follow_gls_formulas(wrap):
    image = RNG.random((3, 5, 4)).astype(np.float32)
    st = RNG.uniform(-3, 4, size=(2000, 2))
    for flt, reference in ((sp.NEAREST, gl_nearest), (sp.LINEAR, gl_linear)):
        texture = Texture2D(image, wrap_s=wrap, wrap_t=wrap, min_filter=flt, mag_filter=flt)
        np.testing.assert_allclose(texture.sample(st), reference(image, st, wrap), atol=1e-6)


def test_texel_centres():
    image = np.arange(4, dtype=np.float32).reshape(1, 4)
    texture = Texture2D(image, wrap_s=sp.CLAMP_TO_EDGE)
    centres = np.array([[(i + 0.5) / 4, 0.5] for i in range(4)])
    assert texture.sample(centres)[:, 0].tolist() == [0, 1, 2, 3]
    assert texture.sample([[0.25, 0.5]])[0, 0] == 0.5             # half-way between 0 and 1


def test_level_choice_and_the_c_rule():
    """Levels coded by value: level k is k (level 0 a ramp, to see LINEAR vs NEAREST)."""
    def coded(min_filter, mag_filter=sp.LINEAR):
        texture = Texture2D(np.zeros((8, 8)), min_filter=min_filter, mag_filter=mag_filter)
        texture.levels[0][..., 0] = np.arange(8) / 8
        for k, level in enumerate(texture.levels[1:], 1):
            level[..., 0] = k
        return texture

    point = [[0.25, 0.5]]               # between texel centres 1 and 2 of level 0: u = 1.5
    nearest_mip = coded(sp.NEAREST_MIPMAP_NEAREST)
    assert nearest_mip.sample(point, 0.3)[0, 0] == pytest.approx(1.5 / 8)  # c = 1/2: mag
    assert nearest_mip.sample(point, 0.6)[0, 0] == 1.0                   # ceil(1.1) - 1
    assert nearest_mip.sample(point, 1.49)[0, 0] == 1.0
    assert nearest_mip.sample(point, 1.51)[0, 0] == 2.0
    assert nearest_mip.sample(point, 1e9)[0, 0] == 3.0                   # q
    assert coded(sp.NEAREST_MIPMAP_NEAREST, sp.NEAREST).sample(point, 0.3)[0, 0] == 2 / 8
    trilinear = coded(sp.LINEAR_MIPMAP_LINEAR)
    assert trilinear.sample(point, 1.25)[0, 0] == pytest.approx(1.25)
    assert trilinear.sample(point, 2.5)[0, 0] == pytest.approx(2.5)
    assert trilinear.sample(point, 7.0)[0, 0] == 3.0
    assert trilinear.sample(point, -2.0)[0, 0] == pytest.approx(1.5 / 8)
    assert coded(sp.LINEAR_MIPMAP_NEAREST).sample(point, 0.5)[0, 0] == pytest.approx(1.5 / 8)
    assert coded(sp.LINEAR).sample(point, 5.0)[0, 0] == pytest.approx(1.5 / 8)
    assert trilinear.sample(point, np.nan)[0, 0] == pytest.approx(1.5 / 8)   # NaN: mag


def test_lambda_from_derivatives():
    texture = Texture2D(np.zeros((16, 32)), min_filter=sp.LINEAR_MIPMAP_LINEAR)
    for k, level in enumerate(texture.levels):
        level[..., 0] = k
    sampler = texture.sampler()
    # d(sW, tH)/dx = (4, 0), /dy = (0, 3): rho = 4, lambda = 2
    assert texture_2d(sampler, 0.5, 0.5, 4 / 32, 0.0, 0.0, 3 / 16)[0] == pytest.approx(2.0)
    # |(3, 4)| = 5: the lengths, not the largest component
    assert texture_2d(sampler, 0.5, 0.5, 3 / 32, 4 / 16, 0.0, 0.0)[0] == pytest.approx(
        math.log2(5))
    assert texture_2d(sampler, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0)[0] == 0.0   # no derivative
    assert np.isfinite(texture_2d(sampler, 0.5, 0.5, np.inf, np.nan, 1e300, 0.0)).all()


@pytest.mark.parametrize("wrap", [sp.REPEAT, sp.CLAMP_TO_EDGE, sp.MIRRORED_REPEAT])
@pytest.mark.parametrize("flt", [sp.NEAREST, sp.LINEAR, sp.LINEAR_MIPMAP_LINEAR])
def test_extreme_coordinates_read_inside_the_texture(wrap, flt):
    image = RNG.random((3, 5, 4)).astype(np.float32) + 1.0           # texels in [1, 2)
    texture = Texture2D(image, wrap_s=wrap, wrap_t=wrap, min_filter=flt)
    extreme = [np.nan, np.inf, -np.inf, 1e30, -1e30, 1e300, 1e-300, -0.0]
    st = np.array([(s, t) for s in extreme for t in extreme])
    values = texture.sample(st, lod=RNG.choice([np.nan, np.inf, -np.inf, 1e30, 0.7], len(st)))
    assert np.all((values >= 1.0) & (values < 2.0))                 # real texels, blended
    nan_is_zero = texture.sample([[np.nan, np.nan]])
    np.testing.assert_array_equal(nan_is_zero, texture.sample([[0.0, 0.0]]))
    if wrap == sp.REPEAT:                      # 1e30 is an integer: t = 0 exactly
        np.testing.assert_array_equal(texture.sample([[1e30, 0.5]]),
                                      texture.sample([[0.0, 0.5]]))


# -- cube maps --------------------------------------------------------------------------

TABLE = [  # direction, face, s, t by GL 4.6 table 8.19 for r = (rx, ry, rz)
    ((2.0, 0.5, -1.0), 0, (1.0 / 2 + 1) / 2, (-0.5 / 2 + 1) / 2),
    ((-2.0, 0.5, -1.0), 1, (-1.0 / 2 + 1) / 2, (-0.5 / 2 + 1) / 2),
    ((0.5, 2.0, -1.0), 2, (0.5 / 2 + 1) / 2, (-1.0 / 2 + 1) / 2),
    ((0.5, -2.0, -1.0), 3, (0.5 / 2 + 1) / 2, (1.0 / 2 + 1) / 2),
    ((0.5, -1.0, 2.0), 4, (0.5 / 2 + 1) / 2, (1.0 / 2 + 1) / 2),
    ((0.5, -1.0, -2.0), 5, (-0.5 / 2 + 1) / 2, (1.0 / 2 + 1) / 2),
]


@pytest.mark.parametrize("direction, face, s, t", TABLE)
def test_every_row_of_the_face_table(direction, face, s, t):
    assert cube_face(*direction) == pytest.approx((face, s, t))
    for scale in (1e-30, 1e30):
        assert cube_face(*(scale * np.array(direction))) == pytest.approx((face, s, t))
    assert cube_direction(face, s, t) == pytest.approx(tuple(np.array(direction) / 2))


def test_lecture_example_ties_and_zero():
    assert cube_face(-3.2, 5.1, -8.4)[0] == 5                        # -Z
    assert cube_face(1, 1, 0)[0] == 2 and cube_face(-1, -1, 0)[0] == 3   # Y over X
    assert cube_face(1, 0, 1)[0] == 4 and cube_face(0, -1, -1)[0] == 5   # Z over X, Y
    assert cube_face(1, 1, 1)[0] == 4 and cube_face(-1, -1, -1)[0] == 5
    assert cube_face(0, 0, 0) == (4, 0.5, 0.5)                       # +Z's centre
    face, s, t = cube_face(np.nan, 0, 0)
    assert face == 4 and math.isnan(s)                  # and the sampler reads s = 0
    cube = CubeMap(RNG.random((6, 4, 4, 4), dtype=np.float32), seamless=True)
    odd = np.array([[0, 0, 0], [np.nan, 0, 0], [np.inf, 0, 0], [np.inf, -np.inf, np.nan],
                    [1e-30, 1e-30, 1e-30], [1e30, -1e30, 1e30], [1, 1, 0]])
    assert np.isfinite(cube.sample(odd)).all()
    np.testing.assert_array_equal(cube.sample([[0, 0, 0]]), cube.sample([[0, 0, 1]]))


def test_a_2d_sampler_in_a_cube_lookup_stays_inside_its_store():
    texture = Texture2D(np.full((2, 2), 0.5))
    for r in [(1, 0, 0), (-1, 0, 0), (0, -1, 0), (0, 0, -1)]:
        assert texture_cube(texture.sampler(), *r) == (0.5, 0.0, 0.0, 1.0)


def test_cube_direction_inverts_cube_face():
    for r in RNG.normal(size=(200, 3)):
        face, s, t = cube_face(*r)
        np.testing.assert_allclose(cube_direction(face, s, t), r / np.abs(r).max(), atol=1e-12)


def test_seamless_filters_across_a_face_edge():
    faces = np.zeros((6, 2, 2, 4), dtype=np.float32)
    faces[0] = 1.0                                                   # +X white, +Z black
    direction = [[1.0, 0.0, 1.0 + 1e-9]]         # on the +X/+Z edge, just inside +Z
    seamless = CubeMap(faces, seamless=True).sample(direction)[0, 0]
    clamped = CubeMap(faces, seamless=False).sample(direction)[0, 0]
    assert clamped == 0.0 and seamless == pytest.approx(0.5, abs=1e-6)
    assert CubeMap(faces, min_filter=sp.NEAREST, mag_filter=sp.NEAREST,
                   seamless=True).sample(direction)[0, 0] == 0.0      # NEAREST never crosses


def test_seamless_corner_is_the_mean_of_its_three_texels():
    faces = np.zeros((6, 1, 1, 4), dtype=np.float32)
    faces[0], faces[2], faces[4] = 0.3, 0.6, 0.9                    # +X, +Y, +Z
    corner = CubeMap(faces, seamless=True).sample([[1.0, 1.0, 1.0]])[0, 0]
    assert corner == pytest.approx((0.3 + 0.6 + 0.9) / 3, abs=1e-6)


# -- lat-long and sphere maps -------------------------------------------------------------

def test_latlong_coordinates():
    assert latlong_coords(1, 0, 0) == pytest.approx((0.0, 0.5))
    assert latlong_coords(0, 1, 0) == pytest.approx((0.25, 0.5))
    assert latlong_coords(-1, 0, 0) == pytest.approx((0.5, 0.5))
    assert latlong_coords(0, -1, 0) == pytest.approx((0.75, 0.5))
    assert latlong_coords(0, 0, -1)[1] == 0.0 and latlong_coords(0, 0, 1)[1] == 1.0
    u, v = latlong_coords(1, -1e-17, 0)               # just below the seam
    assert 0.0 <= u < 1.0 and v == pytest.approx(0.5)
    assert latlong_coords(0, 0, 0) == (0.0, 1.0)
    for r in RNG.normal(size=(100, 3)):
        rho, phi = math.acos(-r[2] / np.linalg.norm(r)), math.atan2(r[1], r[0]) % (2 * math.pi)
        assert latlong_coords(*r) == pytest.approx((phi / (2 * math.pi), rho / math.pi))
        assert latlong_coords(*(1e30 * r)) == pytest.approx(latlong_coords(*r))
        assert latlong_coords(*(1e-30 * r)) == pytest.approx(latlong_coords(*r))


def test_latlong_sampling_wraps_at_the_seam_and_clamps_at_the_poles():
    image = np.zeros((4, 8), dtype=np.float32)
    image[:, 0], image[:, 7] = 1.0, 0.5
    texture = latlong_texture(image)
    assert texture.wrap_s == sp.REPEAT and texture.wrap_t == sp.CLAMP_TO_EDGE
    seam = texture.sample([[0.0, 0.5]])[0, 0]                       # between columns 7 and 0
    assert seam == pytest.approx(0.75)
    poles = np.array([[0, 0, 1], [0, 0, -1], [1e-30, 0, 1], [0, 0, 0], [1, -1e-300, 0],
                      [np.inf, 0, 0], [np.nan, 1, 0]])
    from softpipe.textures import texture_latlong
    assert all(np.isfinite(texture_latlong(texture.sampler(), *r)).all() for r in poles)


def test_sphere_map_gl_formula_equals_the_lecture_normal_form():
    for r in RNG.normal(size=(200, 3)):
        r = r / np.linalg.norm(r)
        m = 2 * math.sqrt(r[0] ** 2 + r[1] ** 2 + (r[2] + 1) ** 2)
        s, t = sphere_map_coords(*r)
        assert (s, t) == pytest.approx((r[0] / m + 0.5, r[1] / m + 0.5))
        n = sphere_map_normal(*r)
        assert np.linalg.norm(n) == pytest.approx(1.0)
        assert (n[0] / 2 + 0.5, n[1] / 2 + 0.5) == pytest.approx((s, t))
        # n is half-way between r and the eye direction (0, 0, 1)
        half = r + (0, 0, 1)
        np.testing.assert_allclose(n, half / np.linalg.norm(half), atol=1e-12)
    assert sphere_map_coords(0, 0, 1) == (0.5, 0.5)


def test_sphere_map_singular_direction_is_finite():
    assert sphere_map_coords(0, 0, -1) == (1.0, 0.5)
    assert sphere_map_coords(0, 0, -5) == (1.0, 0.5)
    assert sphere_map_coords(1e-30, 0, -1) == pytest.approx((1.0, 0.5))
    assert sphere_map_coords(0, 1e-8, -1) == pytest.approx((0.5, 1.0))
    for r in [(0, 0, 0), (1e30, 1e30, -1e30), (np.inf, 0, 0), (np.nan, 0, 0), (1e-300, 0, -1)]:
        assert np.isfinite(sphere_map_coords(*r)).all()
        assert np.isfinite(sphere_map_normal(*r)).all()


# -- bad input --------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, error, name", [
    ({"image": np.zeros((0, 4))}, ValueError, "image"),
    ({"image": np.zeros((2, 2, 5))}, ValueError, "image"),
    ({"image": np.zeros((2,))}, ValueError, "image"),
    ({"image": np.full((2, 2), np.nan)}, ValueError, "image"),
    ({"image": np.full((2, 2), 1e39)}, ValueError, "image"),
    ({"image": np.zeros((2, 2), dtype=np.int32)}, TypeError, "image"),
    ({"image": "picture.png"}, TypeError, "image"),
    ({"image": np.zeros((2, 2)), "wrap_s": sp.LINEAR}, ValueError, "wrap_s"),
    ({"image": np.zeros((2, 2)), "wrap_t": 7}, ValueError, "wrap_t"),
    ({"image": np.zeros((2, 2)), "min_filter": sp.REPEAT}, ValueError, "min_filter"),
    ({"image": np.zeros((2, 2)), "mag_filter": sp.LINEAR_MIPMAP_LINEAR}, ValueError,
     "mag_filter"),
    ({"image": np.zeros((2, 2)), "mag_filter": "linear"}, TypeError, "mag_filter"),
])
def test_bad_textures_name_the_parameter(kwargs, error, name):
    with pytest.raises(error, match=f"^{re.escape(name)}"):
        Texture2D(**kwargs)


@pytest.mark.parametrize("faces, name", [
    (np.zeros((5, 2, 2, 3)), "faces"),
    (np.zeros((6, 2, 3, 3)), "faces"),                                  # not square
    ([np.zeros((2, 2, 3))] * 5 + [np.zeros((4, 4, 3))], "faces"),      # different sizes
    ([np.zeros((2, 2, 3))] * 5, "faces"),
    ([np.zeros((2, 2, 3))] * 5 + [np.zeros((2, 2, 6))], "faces[5]"),   # channels
    ([np.zeros((2, 2, 3))] * 5 + [np.full((2, 2, 3), np.nan)], "faces[5]"),
    ([np.zeros((2, 2, 3))] * 5 + [np.zeros((0, 0, 3))], "faces[5]"),
])
def test_bad_cube_maps_name_the_parameter(faces, name):
    with pytest.raises(ValueError, match=f"^{re.escape(name)}"):
        CubeMap(faces)
    with pytest.raises(TypeError, match="^seamless"):
        CubeMap(np.zeros((6, 2, 2)), seamless="yes")


def test_bad_sample_points_name_the_parameter():
    with pytest.raises(ValueError, match="^st"):
        Texture2D(np.zeros((2, 2))).sample(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="^directions"):
        CubeMap(np.zeros((6, 2, 2))).sample(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="^lod"):
        CubeMap(np.zeros((6, 2, 2))).sample(np.zeros((3, 3)), lod=np.zeros(2))
