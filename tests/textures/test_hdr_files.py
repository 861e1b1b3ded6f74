"""Radiance .hdr and OpenEXR .exr environment maps (the extra ``hdr``, OpenImageIO):
small files written here by OpenImageIO's writer load as float32 with values above 1,
top row first like every loader, and are checked as the other files are. Without the
extra these tests skip, unless the environment variable CI is set: there they fail."""

import os
import sys

import numpy as np
import pytest

import softpipe as sp
from softpipe.textures import load_cross, load_cube_map, load_latlong
from softpipe.textures.sources import cube_to_cross
from softpipe.textures.texture import MAX_TEXTURE_SIZE


@pytest.fixture
def oiio():
    try:
        import OpenImageIO
    except ImportError:
        message = 'OpenImageIO not installed (pip install -e ".[hdr]")'
        # openimageio's wheels need NumPy 2: CI's minimum-versions job (NumPy 1) cannot
        # install the extra, every other CI job must test it
        if os.environ.get("CI") and int(np.__version__.split(".")[0]) >= 2:
            pytest.fail(f"CI is set, so the HDR loaders must be tested: {message}")
        pytest.skip(message)
    return OpenImageIO


def write(oiio, path, pixels, pixel_type="float"):
    """An (H, W, C) float32 image as the file ``path``, row 0 its top row."""
    pixels = np.ascontiguousarray(pixels, dtype=np.float32)
    height, width, channels = pixels.shape
    output = oiio.ImageOutput.create(str(path))
    assert output.open(str(path), oiio.ImageSpec(width, height, channels, pixel_type))
    assert output.write_image(pixels), output.geterror()
    output.close()
    return path


def bright(height=4, width=8, channels=3, seed=0):
    """Values from 0.01 to 50: well above 1, each row and column different."""
    rng = np.random.default_rng(seed)
    return (0.01 + 50.0 * rng.random((height, width, channels))).astype(np.float32)


def assert_close(texels, pixels, suffix):
    """EXR floats exactly; RGBE's three 8-bit mantissas share the largest channel's
    exponent, so each channel is within 1/128 of its pixel's largest."""
    if suffix.lower() == ".exr":
        np.testing.assert_array_equal(texels, pixels)
    else:
        error = np.abs(texels - pixels).max(axis=-1)
        assert np.all(error <= pixels.max(axis=-1) / 128), error.max()


@pytest.mark.parametrize("suffix", [".exr", ".hdr"])
def test_latlong_keeps_values_above_1_and_the_top_row_first(oiio, tmp_path, suffix):
    pixels = bright()
    latlong = load_latlong(write(oiio, tmp_path / f"sky{suffix}", pixels))
    texels = latlong.levels[0]
    assert texels.dtype == np.float32 and texels.max() > 40.0
    assert_close(texels[..., :3], pixels, suffix)
    np.testing.assert_array_equal(texels[..., 3], 1.0)
    assert latlong.wrap_s == sp.REPEAT and latlong.wrap_t == sp.CLAMP_TO_EDGE


def test_the_sampler_returns_values_above_1(oiio, tmp_path):
    pixels = np.full((2, 4, 3), 9.5, dtype=np.float32)
    latlong = load_latlong(write(oiio, tmp_path / "flat.exr", pixels))
    np.testing.assert_allclose(latlong.sample([[0.3, 0.6]])[0], [9.5, 9.5, 9.5, 1.0])


def test_half_float_rgba_and_grey_exr(oiio, tmp_path):
    rgba = bright(channels=4)
    texels = load_latlong(write(oiio, tmp_path / "rgba.exr", rgba, "half")).levels[0]
    np.testing.assert_allclose(texels, rgba, rtol=1e-3)               # half: 11-bit mantissas
    grey = bright(channels=1)
    texels = load_latlong(write(oiio, tmp_path / "grey.exr", grey)).levels[0]
    np.testing.assert_array_equal(texels[..., :3], np.repeat(grey, 3, axis=2))


def test_cube_map_from_six_exr_faces_and_a_cross_from_one_hdr(oiio, tmp_path):
    faces = np.stack([bright(4, 4, seed=k) for k in range(6)])
    paths = [write(oiio, tmp_path / f"face{k}.exr", face) for k, face in enumerate(faces)]
    cube = load_cube_map(paths)
    np.testing.assert_array_equal(cube.faces[..., :3], faces)
    cross = write(oiio, tmp_path / "cross.HDR", cube_to_cross(cube)[..., :3])
    assert_close(load_cross(cross).faces[..., :3], faces, ".hdr")


def test_a_missing_reader_names_the_file_and_the_extra(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "OpenImageIO", None)           # its import fails
    path = tmp_path / "sky.exr"
    with pytest.raises(ImportError) as error:
        load_latlong(path)
    message = str(error.value)
    assert "\n" not in message and str(path) in message
    assert 'pip install "softpipe[hdr]"' in message


def test_too_large_damaged_and_non_finite_files_are_refused(oiio, tmp_path):
    wide = write(oiio, tmp_path / "wide.exr", np.zeros((1, MAX_TEXTURE_SIZE + 1, 1)))
    with pytest.raises(ValueError, match=r"path: .*wide.exr is 16385x1 .*MAX_TEXTURE_SIZE"):
        load_latlong(wide)
    damaged = tmp_path / "damaged.hdr"
    damaged.write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 9 +X 9\n" + b"\x02" * 7)
    for path in (damaged, tmp_path / "missing.exr"):
        with pytest.raises(ValueError, match="path: cannot read") as error:
            load_latlong(path)
        assert "\n" not in str(error.value)
    pixels = bright()
    pixels[1, 2, 0] = np.inf
    with pytest.raises(ValueError, match="NaN or infinite"):
        load_latlong(write(oiio, tmp_path / "inf.exr", pixels))
