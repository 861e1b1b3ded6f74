"""GL_TEXTURE_LOD_BIAS (GL 4.6 eq. 8.6: lambda = lambda_base + bias_texobj, then
GL's level rules): a texture's ``lod_bias`` added to the lambda of implicit-derivative
lookups and of textureLod alike. References: GL's level rules on textures whose level k
holds the value k, and the same texture without a bias at lod + bias; llvmpipe is
compared in tests/gl/test_textures_vs_gl.py."""

from __future__ import annotations

import re

import numpy as np
import pytest

import softpipe as sp
from softpipe.textures import CubeMap, Texture2D, texture_2d, texture_cube
from softpipe.textures.texture import MAX_TEXTURE_LOD_BIAS

MIPMAPPED = (sp.NEAREST_MIPMAP_NEAREST, sp.LINEAR_MIPMAP_NEAREST, sp.NEAREST_MIPMAP_LINEAR,
             sp.LINEAR_MIPMAP_LINEAR)
BIASES = (0.5, -0.75, 0.06, -0.06, 2.25, MAX_TEXTURE_LOD_BIAS, -MAX_TEXTURE_LOD_BIAS)


def level_coded_2d(min_filter: int, lod_bias: float = 0.0) -> Texture2D:
    """32 x 32; level k is the constant k in red."""
    texture = Texture2D(np.zeros((32, 32)), min_filter=min_filter, lod_bias=lod_bias)
    for k, level in enumerate(texture.levels):
        level[..., 0] = k
    return texture


def level_coded_cube(min_filter: int, lod_bias: float = 0.0) -> CubeMap:
    cube = CubeMap(np.zeros((6, 16, 16)), min_filter=min_filter, lod_bias=lod_bias)
    for k, level in enumerate(cube.levels):
        level[..., 0] = k
    return cube


def test_trilinear_reads_lambda_plus_the_bias():
    """LINEAR_MIPMAP_LINEAR of level-coded textures reads lambda itself (eq. 8.23):
    lod + bias, clamped to [0, q]."""
    for lod, bias, expected in ((0.25, 1.0, 1.25), (2.0, -0.5, 1.5), (3.0, 0.75, 3.75),
                                (0.5, -2.0, 0.0), (4.5, 0.25, 4.75), (1.0, 16.0, 5.0)):
        texture = level_coded_2d(sp.LINEAR_MIPMAP_LINEAR, bias)
        assert texture.sample([[0.3, 0.6]], lod)[0, 0] == pytest.approx(expected, abs=1e-12)
        cube = level_coded_cube(sp.LINEAR_MIPMAP_LINEAR, bias)
        expected = min(expected, 4.0)                                 # 16 x 16: q = 4
        assert cube.sample([[0.2, -1.0, 0.4]], lod)[0, 0] == pytest.approx(expected, abs=1e-12)


def test_implicit_lambda_and_lambda_zero_lookups_are_biased():
    """texture_2d: lambda_base = log2(rho) from the derivatives (rho = 4: 2); the
    lambda 0 lookups (texture_cube, sample without lod) read the bias alone."""
    for bias, expected in ((0.5, 2.5), (-1.25, 0.75), (-3.0, 0.0), (1.5, 3.5)):
        sampler = level_coded_2d(sp.LINEAR_MIPMAP_LINEAR, bias).sampler()
        value = texture_2d(sampler, 0.5, 0.5, 4 / 32, 0.0, 0.0, 4 / 32)[0]
        assert value == pytest.approx(expected, abs=1e-12), bias
    cube = level_coded_cube(sp.LINEAR_MIPMAP_LINEAR, 1.5)
    assert texture_cube(cube.sampler(), 0.3, 0.2, -1.0)[0] == pytest.approx(1.5, abs=1e-12)
    assert level_coded_2d(sp.LINEAR_MIPMAP_LINEAR, 2.75).sample([[0.1, 0.1]])[0, 0] == \
        pytest.approx(2.75, abs=1e-12)


@pytest.mark.parametrize("min_filter", MIPMAPPED)
@pytest.mark.parametrize("bias", BIASES)
def test_a_bias_is_the_same_lookup_at_lod_plus_bias(min_filter, bias):
    """Every mipmapped filter (with its c rule), 2D and cube, random images: sampling a
    texture with lod_bias b at lod equals sampling it without a bias at lod + b, exactly,
    also around the level switch points and for NaN and infinite lods."""
    rng = np.random.default_rng(1)
    image, faces = rng.random((32, 32, 4)), rng.random((6, 16, 16, 4))
    lods = np.concatenate([rng.uniform(-3, 8, 500), np.arange(-2, 7, 0.5),
                           [np.nan, np.inf, -np.inf, 1e300]])
    st = rng.uniform(-0.5, 1.5, (len(lods), 2))
    directions = rng.normal(size=(len(lods), 3))
    biased = Texture2D(image, min_filter=min_filter, lod_bias=bias)
    assert abs(biased.lod_bias - bias) <= 2.0 ** -33
    plain = Texture2D(image, min_filter=min_filter)
    np.testing.assert_array_equal(biased.sample(st, lods),
                                  plain.sample(st, lods + biased.lod_bias))
    biased_cube = CubeMap(faces, min_filter=min_filter, seamless=True, lod_bias=bias)
    plain_cube = CubeMap(faces, min_filter=min_filter, seamless=True)
    np.testing.assert_array_equal(biased_cube.sample(directions, lods),
                                  plain_cube.sample(directions, lods + biased_cube.lod_bias))


def test_the_bias_is_in_the_sampler_as_fixed_point():
    """params[5] = bias / 2^-32, int64 like the other five: the tuple keeps its types."""
    texture = Texture2D(np.zeros((4, 4)), lod_bias=-0.5)
    params = texture.sampler()[2]
    assert params.dtype == np.int64 and params.shape == (6,)
    assert params[5] == -(2 ** 31) and texture.lod_bias == -0.5
    assert Texture2D(np.zeros((4, 4))).lod_bias == 0.0
    assert CubeMap(np.zeros((6, 2, 2)), lod_bias=np.float32(0.25)).lod_bias == 0.25
    with pytest.raises(AttributeError):
        texture.lod_bias = 1.0                        # type: ignore[misc]


@pytest.mark.parametrize("value, error", [
    (MAX_TEXTURE_LOD_BIAS + 1e-9, ValueError), (-17, ValueError), (np.nan, ValueError),
    (np.inf, ValueError), ("0.5", TypeError), (True, TypeError), (None, TypeError),
    (1 + 0j, TypeError),
])
def test_bad_biases_name_the_parameter(value, error):
    with pytest.raises(error, match=f"^{re.escape('lod_bias')}"):
        Texture2D(np.zeros((2, 2)), lod_bias=value)
    with pytest.raises(error, match="^lod_bias"):
        CubeMap(np.zeros((6, 2, 2)), lod_bias=value)
