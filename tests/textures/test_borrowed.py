"""The fragment loop's borrowed samplers: the same texels, no reference counts, and no
way for a borrowed view to reach Python."""

import sys

import numpy as np
import pytest
from numba import njit

from softpipe.constants import LINEAR
from softpipe.textures import CubeMap, Texture2D
from softpipe.textures.borrowed import borrowed_sampler
from softpipe.textures.sampling import texture_2d, texture_cube


@njit(cache=False)
def _lookups(sampler, cube, points, out):
    """texture_2d and texture_cube of every point, through borrowed samplers."""
    mine, env = borrowed_sampler(sampler), borrowed_sampler(cube)
    for k in range(points.shape[0]):
        s, t = points[k, 0], points[k, 1]
        a = texture_2d(mine, s, t, 0.01, 0.0, 0.0, 0.01)
        b = texture_cube(env, s - 0.5, t - 0.5, 1.0 - s)
        for c in range(4):
            out[k, c] = a[c]
            out[k, 4 + c] = b[c]


def test_borrowed_samplers_read_the_same_texels_and_leave_the_counts_as_they_were():
    rng = np.random.default_rng(3)
    texture = Texture2D(rng.random((16, 8, 4)).astype(np.float32))
    cube = CubeMap(rng.random((6, 8, 8, 4)).astype(np.float32), min_filter=LINEAR,
                   mag_filter=LINEAR)
    sampler, env = texture.sampler(), cube.sampler()
    points = rng.random((500, 2)) * 3.0 - 1.0
    out = np.empty((500, 8))
    before = [sys.getrefcount(a) for a in (*sampler, *env)]
    _lookups(sampler, env, points, out)
    assert [sys.getrefcount(a) for a in (*sampler, *env)] == before
    assert np.array_equal(out[:, :4], texture.sample(points, np.zeros(500)))
    directions = np.column_stack([points[:, 0] - 0.5, points[:, 1] - 0.5, 1.0 - points[:, 0]])
    assert np.array_equal(out[:, 4:], cube.sample(directions))


def test_a_borrowed_sampler_cannot_be_made_in_python():
    sampler = Texture2D(np.ones((2, 2, 4), dtype=np.float32)).sampler()
    with pytest.raises(NotImplementedError):
        borrowed_sampler(sampler)
