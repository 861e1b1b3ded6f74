"""Environment and decal sources: loaders read back what imageio wrote, cross layouts
are assembled here by hand, and bad input names the parameter."""

import imageio.v3 as iio
import numpy as np
import pytest

import softpipe as sp
from softpipe.lecture import procedural_environment, render_cube_map
from softpipe.textures.cube import CubeMap
from softpipe.textures.sources import (
    checker_decal,
    cube_to_cross,
    load_cross,
    load_cube_map,
    load_decal,
    load_latlong,
)


def random_faces(size, channels=4, seed=0):
    rng = np.random.default_rng(seed)
    return rng.integers(0, 256, (6, size, size, channels), dtype=np.uint8)


def write_faces(tmp_path, faces):
    paths = []
    for k, face in enumerate(faces):
        path = tmp_path / f"face{k}.png"
        iio.imwrite(path, face)
        paths.append(path)
    return paths


def test_load_cube_map_keeps_each_files_top_row_as_t0(tmp_path):
    faces = random_faces(8)
    cube = load_cube_map(write_faces(tmp_path, faces), min_filter=sp.NEAREST,
                         mag_filter=sp.NEAREST)
    np.testing.assert_array_equal(cube.faces, faces / np.float32(255.0))
    # +X's texel (i, j) = (0, 0) is at s, t ~ 0: direction (1, -tc, -sc) ~ (1, 1, 1)
    np.testing.assert_allclose(cube.sample([[1.0, 0.99, 0.99]])[0], faces[0, 0, 0] / 255.0,
                               atol=1e-6)


def test_load_cube_map_expands_grey_files_to_luminance(tmp_path):
    grey = random_faces(4, channels=1)[..., 0]
    cube = load_cube_map(write_faces(tmp_path, grey))
    for channel in range(3):
        np.testing.assert_array_equal(cube.faces[..., channel], grey / np.float32(255.0))
    assert np.all(cube.faces[..., 3] == 1.0)


def test_load_cube_map_rejects_bad_faces(tmp_path):
    faces = list(random_faces(8, channels=3))
    faces[3] = faces[3][:4, :4]
    with pytest.raises(ValueError, match=r"paths\[3\]"):
        load_cube_map(write_faces(tmp_path, faces))
    faces = list(random_faces(8, channels=3))
    faces[0] = faces[0][:, :6]
    with pytest.raises(ValueError, match=r"paths\[0\].*square"):
        load_cube_map(write_faces(tmp_path, faces))
    faces = list(random_faces(8, channels=3))
    faces[5] = np.concatenate([faces[5], faces[5][..., :1]], axis=2)
    with pytest.raises(ValueError, match=r"paths\[5\].*channels"):
        load_cube_map(write_faces(tmp_path, faces))
    with pytest.raises(ValueError, match="paths"):
        load_cube_map(write_faces(tmp_path, random_faces(8))[:5])
    with pytest.raises(TypeError, match="paths"):
        load_cube_map(str(tmp_path / "face0.png"))
    with pytest.raises(ValueError, match=r"paths\[0\].*cannot read"):
        load_cube_map([tmp_path / "missing.png"] * 6)


def horizontal_cross(faces):
    """The layout written out: row 1 is -X +Z +X -Z, +Y above +Z, -Y below it."""
    n = faces.shape[1]
    image = np.zeros((3 * n, 4 * n, faces.shape[3]), dtype=faces.dtype)
    cells = {1: (1, 0), 4: (1, 1), 0: (1, 2), 5: (1, 3), 2: (0, 1), 3: (2, 1)}
    for face, (row, col) in cells.items():
        image[row * n:(row + 1) * n, col * n:(col + 1) * n] = faces[face]
    return image


def vertical_cross(faces):
    """+Y, then -X +Z +X, then -Y, then -Z turned by 180 degrees, in the middle column."""
    n = faces.shape[1]
    image = np.zeros((4 * n, 3 * n, faces.shape[3]), dtype=faces.dtype)
    image[0:n, n:2 * n] = faces[2]
    image[n:2 * n, 0:n], image[n:2 * n, n:2 * n] = faces[1], faces[4]
    image[n:2 * n, 2 * n:] = faces[0]
    image[2 * n:3 * n, n:2 * n] = faces[3]
    image[3 * n:, n:2 * n] = np.rot90(faces[5], 2)
    return image


@pytest.mark.parametrize("layout", ["horizontal", "vertical"])
def test_load_cross_reads_both_layouts(tmp_path, layout):
    faces = random_faces(6)
    build = horizontal_cross if layout == "horizontal" else vertical_cross
    path = tmp_path / f"{layout}.png"
    iio.imwrite(path, build(faces))
    cube = load_cross(path)
    np.testing.assert_array_equal(cube.faces, faces / np.float32(255.0))
    np.testing.assert_array_equal(np.rint(cube_to_cross(cube, layout) * 255), build(faces))


def test_the_cross_of_a_rendered_environment_is_continuous_across_its_edges():
    """The horizontal cross of GL face images is the unfolded cube: each pair of cells
    that share an edge in the cross shows nearly the same colours along it (the camera
    stands off the grid, so no checker line runs along a seam)."""
    cube = render_cube_map(procedural_environment, (0.3, 0.0, 0.4), 32, hdr=True)
    cross = cube_to_cross(cube)
    n = 32
    seams = [(cross[n:2 * n, k * n - 1], cross[n:2 * n, k * n]) for k in (1, 2, 3)]
    seams += [(cross[n - 1, n:2 * n], cross[n, n:2 * n]),
              (cross[2 * n - 1, n:2 * n], cross[2 * n, n:2 * n])]
    for left, right in seams:
        assert np.median(np.abs(left - right)) < 0.05


def test_load_cross_rejects_other_aspect_ratios(tmp_path):
    path = tmp_path / "square.png"
    iio.imwrite(path, np.zeros((12, 12, 3), dtype=np.uint8))
    with pytest.raises(ValueError, match="path.*4:3.*3:4"):
        load_cross(path)
    iio.imwrite(path, np.zeros((9, 10, 3), dtype=np.uint8))
    with pytest.raises(ValueError, match="path"):
        load_cross(path)


def test_load_latlong_wraps_in_u_and_clamps_in_v(tmp_path):
    image = np.random.default_rng(1).integers(0, 256, (8, 16, 3), dtype=np.uint8)
    path = tmp_path / "latlong.png"
    iio.imwrite(path, image)
    texture = load_latlong(path)
    assert (texture.wrap_s, texture.wrap_t) == (sp.REPEAT, sp.CLAMP_TO_EDGE)
    np.testing.assert_array_equal(texture.levels[0][..., :3], image / np.float32(255.0))


def test_load_decal_flips_so_the_picture_bottom_is_t0(tmp_path):
    image = np.random.default_rng(2).integers(0, 256, (5, 7, 4), dtype=np.uint8)
    path = tmp_path / "decal.png"
    iio.imwrite(path, image)
    np.testing.assert_array_equal(load_decal(path).levels[0], image[::-1] / np.float32(255.0))
    np.testing.assert_array_equal(load_decal(path, flip=False).levels[0],
                                  image / np.float32(255.0))
    decal = load_decal(path, wrap_s=sp.CLAMP_TO_EDGE, min_filter=sp.LINEAR_MIPMAP_LINEAR)
    assert decal.wrap_s == sp.CLAMP_TO_EDGE and len(decal.levels) == 3


class _PathLike:
    """An os.PathLike that is neither a str nor a pathlib.Path."""

    def __init__(self, path):
        self.path = path

    def __fspath__(self):
        return str(self.path)


def test_load_decal_reads_any_path_like(tmp_path):
    image = np.random.default_rng(3).integers(0, 256, (4, 6, 3), dtype=np.uint8)
    iio.imwrite(tmp_path / "decal.png", image)
    decal = load_decal(_PathLike(tmp_path / "decal.png"), flip=False)
    np.testing.assert_array_equal(decal.levels[0][..., :3], image / np.float32(255.0))


def test_checker_decal():
    decal = checker_decal(8, 4, colors=((1, 0, 0), (0, 0, 1, 0.5)))
    texels = decal.levels[0]
    assert texels.shape == (8, 8, 4)
    np.testing.assert_array_equal(texels[0, 0], [1, 0, 0, 1])
    np.testing.assert_array_equal(texels[0, 2], [0, 0, 1, 0.5])
    np.testing.assert_array_equal(texels[2, 2], [1, 0, 0, 1])
    np.testing.assert_array_equal(texels[1, 1], texels[0, 0])
    with pytest.raises(ValueError, match="cells"):
        checker_decal(4, 8)
    with pytest.raises(ValueError, match="colors"):
        checker_decal(8, 2, colors=((1, 0, 0),))
    with pytest.raises(ValueError, match="size"):
        checker_decal(0, 1)


def test_procedural_environment_differs_in_every_direction():
    """The colours just above the horizon (side faces), the zenith and the nadir are
    pairwise distinct, so a swapped face shows."""
    cube = render_cube_map(procedural_environment, (0.0, 0.0, 0.0), 16)
    rows = [7, 7, 8, 8, 7, 7]           # side faces: row 7 is just above the horizon
    seen = np.array([cube.faces[f, rows[f], 8, :3] for f in range(6)])
    distance = np.linalg.norm(seen[:, None] - seen[None, :], axis=-1)
    assert np.all(distance[~np.eye(6, dtype=bool)] > 0.15), np.round(seen, 3)
    assert isinstance(cube, CubeMap)
