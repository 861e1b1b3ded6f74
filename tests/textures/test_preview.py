"""What a notebook shows for textures, cube maps and a Context (``_repr_png_``): the PNG
decodes to the texels or pixels, in the documented orientation, and a cube map is the
horizontal cross with its faces' names drawn into their cells."""

import imageio.v3 as iio
import numpy as np
import pytest

import softpipe as sp
from softpipe.textures import CubeMap, Texture2D
from softpipe.textures.preview import CROSS_MIN_FACE, as_rgb8, labelled_cross

FACE_COLORS = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 1.0], [0.0, 1.0, 0.0],
                        [1.0, 0.0, 1.0], [0.0, 0.0, 1.0], [1.0, 1.0, 0.0]])
"""+X red, -X cyan, +Y green, -Y magenta, +Z blue, -Z yellow."""
CELLS = {0: (1, 2), 1: (1, 0), 2: (0, 1), 3: (2, 1), 4: (1, 1), 5: (1, 3)}
"""The horizontal cross written out again: (row, column) of each face."""


def decoded(obj) -> np.ndarray:
    return iio.imread(obj._repr_png_())


def test_as_rgb8_clamps_floats_drops_alpha_and_expands_grey():
    image = np.array([[[2.0, -1.0, np.nan, 0.5], [0.5, 0.25, 1.0, 0.0]]])
    np.testing.assert_array_equal(as_rgb8(image), [[[255, 0, 0], [128, 64, 255]]])
    np.testing.assert_array_equal(as_rgb8(np.array([[7, 9]], np.uint8)),
                                  [[[7, 7, 7], [9, 9, 9]]])
    with pytest.raises(ValueError, match="image"):
        as_rgb8(np.zeros((2, 2, 2)))


def test_texture_shows_level_0_with_t0_at_the_bottom():
    rng = np.random.default_rng(1)
    texels = rng.integers(0, 256, (5, 7, 3), dtype=np.uint8)
    texture = Texture2D(texels, min_filter=sp.LINEAR_MIPMAP_LINEAR)
    np.testing.assert_array_equal(decoded(texture), texels[::-1])


def test_texture_values_above_1_show_white():
    texture = Texture2D(np.full((2, 3, 3), 4.0, dtype=np.float32))
    assert np.all(decoded(texture) == 255)


def test_cube_map_shows_the_labelled_cross():
    n = CROSS_MIN_FACE
    cube = CubeMap(np.repeat(np.repeat(FACE_COLORS[:, None, None, :], n, 1), n, 2))
    picture = decoded(cube)
    assert picture.shape == (3 * n, 4 * n, 3)
    expected = np.rint(FACE_COLORS * 255)
    for face, (row, column) in CELLS.items():
        cell = picture[row * n:(row + 1) * n, column * n:(column + 1) * n].reshape(-1, 3)
        is_face = np.all(cell == expected[face], axis=1)
        assert is_face.mean() > 0.9, face                 # the face, under its label
        assert not is_face[0], face                      # the label's box at the top left
        label = cell.reshape(n, n, 3)[:16, :16]
        assert np.any(np.all(label == 255, axis=2)), face    # white ink on
        assert np.any(np.all(label == 0, axis=2)), face      # a black box
    for row, column in [(0, 0), (0, 2), (0, 3), (2, 0), (2, 2), (2, 3)]:
        assert np.all(picture[row * n:(row + 1) * n, column * n:(column + 1) * n] == 255)


def test_the_labels_differ_from_face_to_face():
    n = CROSS_MIN_FACE
    picture = labelled_cross(CubeMap(np.full((6, n, n, 3), 0.5)))
    boxes = {picture[row * n:row * n + 14, column * n:column * n + 20].tobytes()
             for row, column in CELLS.values()}
    assert len(boxes) == 6


def test_a_small_cube_map_is_enlarged_for_its_labels():
    cube = CubeMap(np.repeat(np.repeat(FACE_COLORS[:, None, None, :], 4, 1), 4, 2))
    picture = labelled_cross(cube)
    assert picture.shape == (3 * CROSS_MIN_FACE, 4 * CROSS_MIN_FACE, 3)
    # +X's bottom-right corner, away from the label: red
    np.testing.assert_array_equal(picture[2 * CROSS_MIN_FACE - 1, 3 * CROSS_MIN_FACE - 1],
                                  [255, 0, 0])


def test_a_big_cube_map_gets_bigger_labels():
    small = labelled_cross(CubeMap(np.zeros((6, 64, 64, 3))))
    big = labelled_cross(CubeMap(np.zeros((6, 256, 256, 3))))
    ink_small = np.count_nonzero(np.all(small[64:80, :64] == 255, axis=2))
    ink_big = np.count_nonzero(np.all(big[256:320, :256] == 255, axis=2))
    assert ink_big == 16 * ink_small                  # the same glyphs, 4 x 4 pixels each
