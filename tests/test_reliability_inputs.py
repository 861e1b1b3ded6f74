"""Input reliability: values the state calls, meshes and loaders used to accept (or fail
on with a foreign exception) although they should refuse them, and arrays they shared
with the caller. Each test's docstring names the defect it guards against."""

from __future__ import annotations

import decimal
import struct
import tracemalloc
import zlib

import numpy as np
import pytest
import trimesh
from PIL import Image

import softpipe as sp
from softpipe.cli import load_model
from softpipe.programs.fixed_function import vertex_color
from softpipe.textures import load_decal
from softpipe.textures.texture import MAX_TEXTURE_SIZE

TRIANGLE = np.array([[-0.8, -0.8, 0.0], [0.8, -0.8, 0.0], [0.0, 0.8, 0.0]])


@pytest.fixture
def ctx():
    return sp.Context(8, 8)


# ======================================================================================
# State calls
# ======================================================================================

OVERFLOWING_MATRIX_CALLS = [
    # (id, calls that build the matrix up, the call that would overflow it, its name)
    ("scale", lambda c: c.scale(1e200, 1e200, 1e200), lambda c: c.scale(1e200, 1, 1),
     "scale"),
    ("translate", lambda c: c.translate(1e308, 0, 0), lambda c: c.translate(1e308, 0, 0),
     "translate"),
    ("translate-after-scale", lambda c: c.scale(1e200, 1, 1),
     lambda c: c.translate(1e300, 0, 0), "translate"),
    ("rotate", lambda c: c.load_matrix([1.5e308, 0, 0, 0, 1.5e308, 1, 0, 0] + [0] * 8),
     lambda c: c.rotate(45, 0, 0, 1), "rotate"),
    ("frustum-width-1e-320", lambda c: None, lambda c: c.frustum(0, 1e-320, -1, 1, 1, 2),
     "frustum"),
    ("ortho-depth-1e-320", lambda c: None, lambda c: c.ortho(-1, 1, -1, 1, 0, 1e-320),
     "ortho"),
    ("perspective-aspect-1e-320", lambda c: None, lambda c: c.perspective(60, 1e-320, 1, 2),
     "perspective"),
    ("look_at-far-eye", lambda c: None,
     lambda c: c.look_at((1.7e308,) * 3, (0, 0, 0), (0, 1, 0)), "look_at"),
    ("mult_matrix", lambda c: c.load_matrix(np.full(16, 1e300)),
     lambda c: c.mult_matrix(np.eye(4) * 1e300), "mult_matrix"),
]


@pytest.mark.parametrize("build, call, name", [case[1:] for case in OVERFLOWING_MATRIX_CALLS],
                         ids=[case[0] for case in OVERFLOWING_MATRIX_CALLS])
def test_a_matrix_call_that_would_overflow_is_refused(ctx, build, call, name):
    """Defect: finite arguments whose matrix (or product with the current one) overflows
    to inf or NaN were accepted, leaving a current matrix that poisons every draw."""
    build(ctx)
    before = ctx.get_matrix()
    assert np.all(np.isfinite(before))
    with pytest.raises(ValueError, match=rf"^{name}: .*overflow"):
        call(ctx)
    np.testing.assert_array_equal(ctx.get_matrix(), before)


def test_a_draw_whose_projection_times_modelview_overflows_is_refused(ctx):
    """Defect: two finite matrices whose product overflows reached the vertex program
    as an infinite modelViewProj."""
    ctx.scale(1e200, 1e200, 1e200)
    ctx.matrix_mode(sp.PROJECTION)
    ctx.scale(1e200, 1e200, 1e200)
    with pytest.raises(ValueError, match=r"^draw: .*overflow"):
        ctx.draw(sp.Mesh(TRIANGLE, [[0, 1, 2]]))


@pytest.mark.parametrize("axis", [(1e308, 1e308, 0.0), (5e-324, 5e-324, 0.0),
                                  (1e-200, 1e-200, 0.0)], ids=["huge", "subnormal", "tiny"])
def test_rotate_normalizes_huge_and_tiny_axes(ctx, axis):
    """Defect: |axis| overflowed (1e308) or underflowed (5e-324), giving a zero matrix or
    refusing a nonzero axis; the axis is now scaled by its largest component first."""
    ctx.rotate(90, *axis)
    expected = sp.transforms.rotation(90, 1, 1, 0)
    np.testing.assert_allclose(ctx.get_matrix(), expected, atol=1e-15)


BAD_NUMBERS = [
    ("complex", np.complex128(0.5 + 0.5j), "complex"),
    ("complex-real", np.complex64(1.0), "complex"),
    ("bool", True, "bool"),
    ("numpy-bool", np.bool_(False), "bool"),
    ("str", "0.5", "str"),
    ("decimal", decimal.Decimal("0.5"), "Decimal"),
]

VECTOR_CALLS = [
    # (id, call(ctx, bad value), parameter)
    ("color", lambda c, v: c.color(v, 0, 0), "color"),
    ("clear_color", lambda c, v: c.clear_color(0, v, 0, 1), "clear_color"),
    ("blend_color", lambda c, v: c.blend_color(0, 0, v, 1), "blend_color"),
    ("light", lambda c, v: c.light(sp.LIGHT0, sp.DIFFUSE, (v, 1, 1, 1)), "value"),
    ("light_model", lambda c, v: c.light_model(sp.LIGHT_MODEL_AMBIENT, [v, 0, 0, 1]), "value"),
    ("material", lambda c, v: c.material(sp.FRONT, sp.AMBIENT, (v, 0, 0, 1)), "value"),
    ("look_at", lambda c, v: c.look_at((0, 0, v), (0, 0, -5), (0, 1, 0)), "eye"),
    ("mult_matrix", lambda c, v: c.mult_matrix([v] + [0.0] * 15), "m"),
]


@pytest.mark.parametrize("value, kind", [case[1:] for case in BAD_NUMBERS],
                         ids=[case[0] for case in BAD_NUMBERS])
@pytest.mark.parametrize("call, parameter", [case[1:] for case in VECTOR_CALLS],
                         ids=[case[0] for case in VECTOR_CALLS])
def test_bools_strings_decimals_and_complex_numbers_are_not_numbers(ctx, call, parameter,
                                                                    value, kind):
    """Defect: the vector calls' np.asarray(..., dtype=float) turned True into 1.0, "0.5"
    and Decimal("0.5") into 0.5 and dropped the imaginary part of complex numbers."""
    with pytest.raises(TypeError, match=rf"^{parameter}: .*{kind}"):
        call(ctx, value)


@pytest.mark.parametrize("call, parameter", [
    (lambda c: c.translate(np.complex128(1 + 2j), 0, 0), "x"),
    (lambda c: c.rotate(np.complex64(30), 0, 0, 1), "angle_degrees"),
    (lambda c: c.polygon_offset(1.0, np.complex128(1)), "units"),
], ids=["translate", "rotate", "polygon_offset"])
def test_numpy_complex_scalars_are_not_real_numbers(ctx, call, parameter):
    """Defect: finite_scalar accepted every np.number, complex ones too, and float()
    dropped the imaginary part with only a ComplexWarning."""
    with pytest.raises(TypeError, match=rf"^{parameter}: .*complex"):
        call(ctx)


@pytest.mark.parametrize("array", [np.ones(4, dtype=bool), np.ones(4, dtype=complex),
                                   np.array(["1", "1", "1", "1"])], ids=["bool", "complex", "str"])
def test_arrays_of_bools_strings_or_complex_numbers_are_not_vectors(ctx, array):
    """Defect: the same conversions for whole arrays (a light colour, a matrix)."""
    with pytest.raises(TypeError, match=r"^value: "):
        ctx.light(sp.LIGHT0, sp.DIFFUSE, array)
    with pytest.raises(TypeError, match=r"^m: "):
        ctx.load_matrix(np.resize(array, 16))


def test_real_numbers_of_every_kind_are_still_accepted(ctx):
    """The other side of the two tests above: ints, floats, NumPy real scalars and real
    arrays, mixed, still work. Defect: a float64 array given as a vector (a light's
    colour) was kept, not copied, so the caller's later edits changed the light."""
    ctx.color(np.float32(0.5), np.int64(1), 0, np.uint8(1))
    np.testing.assert_array_equal(ctx.builtin_uniforms()["color"], [0.5, 1, 0, 1])
    diffuse = np.array([1, 0.5, 0.25, 1])
    ctx.light(sp.LIGHT0, sp.DIFFUSE, diffuse)
    diffuse[0] = 0.0
    np.testing.assert_array_equal(ctx.lighting.lights[0].diffuse, [1, 0.5, 0.25, 1])
    ctx.material(sp.FRONT, sp.SPECULAR, np.array([1, 1, 1, 1], dtype=np.int32))
    ctx.translate(np.float16(1), 2, np.int8(3))
    ctx.load_matrix(list(np.eye(4).ravel()))


# ======================================================================================
# Shared arrays
# ======================================================================================

def test_a_mesh_keeps_read_only_copies_of_its_arrays(ctx):
    """Defect: a Mesh kept the caller's arrays, so setting an index to -1 after
    construction bypassed the checks and reached the Numba stages."""
    positions, triangles = TRIANGLE.copy(), np.array([[0, 1, 2]])
    mesh = sp.Mesh(positions, triangles, colors=np.ones((3, 4)))
    ctx.draw(mesh)
    first = ctx.read_pixels()
    triangles[0, 1] = -1
    positions[:] = 5.0
    for array in (mesh.positions, mesh.triangles, mesh.colors):
        assert not array.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 0
    ctx.clear(sp.COLOR_BUFFER_BIT)
    ctx.draw(mesh)
    np.testing.assert_array_equal(ctx.read_pixels(), first)
    np.testing.assert_array_equal(mesh.triangles, [[0, 1, 2]])


def test_a_vertex_program_cannot_change_the_mesh(ctx):
    """Defect: the attribute arrays a vertex program received were the mesh's own, so a
    program that edited them in place changed the mesh for the next draw."""
    blocked = []

    def shrinking(attributes, uniforms):
        try:
            attributes["position"][:, :2] *= 0.5
            attributes["color"][:] = 0.0
        except ValueError:
            blocked.append(True)
        color = attributes["color"]
        return sp.VertexOutput(attributes["position"] @ uniforms["modelViewProj"].T,
                               {"color": color})

    program = sp.Program(shrinking, vertex_color)
    positions = np.hstack([TRIANGLE, np.ones((3, 1))])          # (N, 4): no copy to add w
    mesh = sp.Mesh(positions, [[0, 1, 2]], colors=np.ones((3, 4)))
    ctx.draw(mesh, program)
    first = ctx.read_pixels()
    ctx.clear(sp.COLOR_BUFFER_BIT)
    ctx.draw(mesh, program)
    np.testing.assert_array_equal(ctx.read_pixels(), first)
    np.testing.assert_array_equal(mesh.positions, positions)
    np.testing.assert_array_equal(mesh.colors, np.ones((3, 4)))
    assert blocked == [True, True]
    assert all(not a.flags.writeable for a in sp.Mesh(TRIANGLE, [[0, 1, 2]]).attributes().values())


# ======================================================================================
# Loaders
# ======================================================================================

def _chunk(kind: bytes, data: bytes, crc: int | None = None) -> bytes:
    crc = zlib.crc32(kind + data) if crc is None else crc
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc & 0xFFFFFFFF)


def _paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = np.abs(p - a), np.abs(p - b), np.abs(p - c)
    return np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))


def write_png(path, image: np.ndarray, color_type: int, size=None, header_crc=None) -> None:
    """A non-interlaced PNG of ``image`` (uint8 or uint16), written here because Pillow
    writes no 16-bit colour PNGs: row r uses filter r % 5, so all five filters are read.
    ``size`` claims another (width, height) in the header; ``header_crc`` spoils its CRC."""
    height, width = image.shape[:2]
    samples = image.astype(f">u{image.itemsize}").tobytes()
    rows = np.frombuffer(samples, np.uint8).reshape(height, -1).astype(np.int64)
    step = image.itemsize * (image.shape[2] if image.ndim == 3 else 1)
    data, above = b"", np.zeros(rows.shape[1], np.int64)
    for r, row in enumerate(rows):
        left = np.concatenate([np.zeros(step, np.int64), row[:-step]])
        upper_left = np.concatenate([np.zeros(step, np.int64), above[:-step]])
        guess = [0 * row, left, above, (left + above) // 2, _paeth(left, above, upper_left)]
        data += bytes([r % 5]) + ((row - guess[r % 5]) % 256).astype(np.uint8).tobytes()
        above = row
    width, height = size or (width, height)
    header = struct.pack(">IIBBBBB", width, height, 8 * image.itemsize, color_type, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header, header_crc)
                     + _chunk(b"IDAT", zlib.compress(data)) + _chunk(b"IEND", b""))


def test_a_png_with_a_bad_checksum_is_a_value_error(tmp_path):
    """Defect: Pillow's SyntaxError ("broken PNG file") escaped the loaders."""
    path = tmp_path / "broken.png"
    write_png(path, np.zeros((2, 2, 3), np.uint8), 2, header_crc=12345)
    with pytest.raises(ValueError, match=r"^path: cannot read .*broken\.png: .*checksum"):
        load_decal(path)


@pytest.mark.parametrize("size, limit", [((100000, 100000), r"178956970 pixels"),
                                         ((MAX_TEXTURE_SIZE + 1, 4), rf"{MAX_TEXTURE_SIZE}")],
                         ids=["decompression-bomb", "wider-than-MAX_TEXTURE_SIZE"])
def test_a_png_claiming_a_huge_size_is_refused_from_its_header(tmp_path, monkeypatch, size,
                                                               limit):
    """Defect: a header claiming 100000 x 100000 raised Pillow's DecompressionBombError,
    and one wider than the largest texture was decoded before being refused."""
    path = tmp_path / "huge.png"
    write_png(path, np.zeros((2, 2, 3), np.uint8), 2, size=size)
    import imageio.v3 as iio
    monkeypatch.setattr(iio, "imread", lambda *a, **k: pytest.fail("decoded"))
    with pytest.raises(ValueError, match=rf"^path: .*huge\.png.*{limit}"):
        load_decal(path)


@pytest.mark.parametrize("channels, color_type", [(3, 2), (4, 6), (2, 4)],
                         ids=["RGB", "RGBA", "grey-alpha"])
def test_16_bit_colour_pngs_keep_all_16_bits(tmp_path, channels, color_type):
    """Defect: Pillow reads 16-bit RGB, RGBA and grey-alpha PNGs as 8 bits per sample, so
    their texels were cut to multiples of 257 / 65535 instead of v / 65535."""
    image = np.random.default_rng(3).integers(0, 65536, (6, 5, channels), dtype=np.uint16)
    image[0, 0] = 65535
    image[0, 1] = 1
    path = tmp_path / "deep.png"
    write_png(path, image, color_type)
    texels = load_decal(path, flip=False).levels[0]
    expected = image / np.float32(65535)
    if channels == 2:                                   # grey-alpha: luminance to RGB
        expected = expected[..., [0, 0, 0, 1]]
    np.testing.assert_array_equal(texels[..., :expected.shape[2]], expected)


def test_a_signed_tiff_is_scaled_as_signed_normalized_and_negatives_are_refused(tmp_path):
    """Defect: a signed 32-bit TIFF loaded negative texels (down to -1.0000000005)."""
    path = tmp_path / "signed.tif"
    values = np.array([[0, 1000], [2**30, 2**31 - 1]], dtype=np.int32)
    Image.fromarray(values).save(path)
    texels = load_decal(path, flip=False).levels[0]
    np.testing.assert_allclose(texels[..., 0], values / (2**31 - 1), rtol=1e-7)
    Image.fromarray(values - 5).save(path)
    with pytest.raises(ValueError, match=r"^path: .*signed\.tif.*negative"):
        load_decal(path)


@pytest.mark.parametrize("suffix, text", [
    ("obj", "# café\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
    ("off", "OFF\n# café\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
])
def test_a_text_mesh_file_that_is_not_utf8_loads(tmp_path, suffix, text):
    """Defect: a latin-1 comment made trimesh reach for charset_normalizer, which is no
    dependency: "No module named 'charset_normalizer'"."""
    path = tmp_path / f"cafe.{suffix}"
    path.write_bytes(text.encode("latin-1"))
    model = load_model(path)
    np.testing.assert_array_equal(model.faces, [[0, 1, 2]])
    np.testing.assert_array_equal(model.vertices[1], [1, 0, 0])


def test_loading_a_decal_holds_little_more_than_its_texels(tmp_path):
    """Defect: a uint8 file went through float64 (eight bytes per sample) and a float32
    copy before the texture's own store: at 12000 x 12000 the peak was 5.6 GB."""
    path = tmp_path / "flat.png"
    Image.fromarray(np.full((512, 512, 3), 200, np.uint8)).save(path)
    load_decal(path)                                  # imports imageio and Pillow's plugins
    tracemalloc.start()
    try:
        texture = load_decal(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    texel_bytes = texture.levels[0].nbytes                          # 512 * 512 * 16
    assert peak < 1.4 * texel_bytes, f"peak {peak / texel_bytes:.2f} x the texels"  # was 2.44


# ======================================================================================
# Smaller ones
# ======================================================================================

EMPTY_MESHES = [
    ("Trimesh", lambda: trimesh.Trimesh()),
    ("Trimesh-no-faces", lambda: trimesh.Trimesh(vertices=TRIANGLE)),
    ("lists", lambda: sp.Mesh([], [])),
    ("no-triangles", lambda: {"positions": TRIANGLE, "triangles": []}),
    ("empty-arrays", lambda: {"positions": np.zeros((0, 3)),
                              "triangles": np.zeros((0, 3), dtype=np.int64),
                              "normals": [], "colors": np.zeros((0, 4))}),
]


@pytest.mark.parametrize("make", [case[1] for case in EMPTY_MESHES],
                         ids=[case[0] for case in EMPTY_MESHES])
def test_an_empty_mesh_draws_nothing(ctx, make):
    """Defect: ``ctx.draw(trimesh.Trimesh())`` raised UFuncTypeError (and ``[]`` was no
    triangle list); like glDrawElements with count 0 it draws nothing."""
    ctx.clear_color(0.25, 0.5, 0.75, 1.0)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    before = ctx.read_pixels()
    ctx.draw(make())
    np.testing.assert_array_equal(ctx.read_pixels(), before)


@pytest.mark.parametrize("dtype", [np.uint16, np.uint32, np.uint64])
def test_unsigned_integer_colours_are_normalized(dtype):
    """Defect: only uint8 colours were divided (by 255); uint16 65535 stayed 65535 and
    saturated. GL normalizes every unsigned type by 2^b - 1."""
    top = np.iinfo(dtype).max
    colors = np.array([[top, top // 2 + 1, 0], [0, 0, 0], [top, top, top]], dtype=dtype)
    mesh = sp.Mesh(TRIANGLE, [[0, 1, 2]], colors=colors)
    np.testing.assert_allclose(mesh.colors[0], [1.0, (top // 2 + 1) / top, 0.0], rtol=1e-15)
    if dtype == np.uint16:
        np.testing.assert_allclose(mesh.colors[0, 1], 0.50000762, atol=5e-9)
    assert mesh.attributes()["color"].shape == (3, 4)


def test_signed_integer_colours_are_refused():
    """Defect: signed integer colours were taken as values (int16 32767 saturated), though
    GL would normalize a GL_SHORT colour; a list of ints is int64 and means values, so
    neither reading is safe and they are refused."""
    for colors in (np.full((3, 3), 32767, dtype=np.int16), [[1, 0, 0], [0, 1, 0], [0, 0, 1]]):
        with pytest.raises(TypeError, match=r"^colors: .*signed"):
            sp.Mesh(TRIANGLE, [[0, 1, 2]], colors=colors)
