"""Property-based fuzzing of the public API (hypothesis): random call sequences with
hostile arguments, each draw checked against GL's rules; meshes of every dtype and
layout; users' fragment programs in a subprocess.

Every call must either work or raise ValueError/TypeError whose message starts with the
name of what it is about ("red: ...", "uniforms['k']: ..."), or a softpipe error naming
the user's program; nothing may crash, hang or draw outside the GL rules. Two profiles
(docs/reliability.md): the normal test run runs a few hundred draws; ``-m fuzz`` runs
the long profile, FUZZ_DRAWS draws (10^5 by default), and the terminal summary says how
many draws and refused calls it made.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import softpipe as sp

SIZE = 12
LONG = int(os.environ.get("FUZZ_DRAWS", 100_000))
COUNTS = {"draws": 0, "refused": 0, "programs": 0}
"""What the fuzzing did, for the terminal summary (tests/conftest.py)."""

NAMED = re.compile(r"^[A-Za-z_][\w\[\]'\"., ]*: ")
"""A message that starts with the name of the parameter (or call) it is about."""

FAST = settings(max_examples=60, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

# -- hostile values -------------------------------------------------------------------
numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-2**70, 2**70),
    st.sampled_from([0.0, -0.0, 1e-320, 1e308, -1e308, 0.5, 1.0, 2.0, 255, 256]),
    st.builds(np.float32, st.floats(-1e6, 1e6)), st.builds(np.int64, st.integers(-9, 9)))
hostile = st.one_of(numbers, st.booleans(), st.none(), st.text(max_size=3),
                    st.sampled_from([1 + 2j, np.complex128(1), [1.0, 2.0], (), {}, object()]))
enums = st.one_of(st.sampled_from(sorted(sp.constants.NAMES)), st.integers(-5, 0x10000))


def calls():
    """(method, args) of Context's state calls, arguments mostly plausible, some hostile."""
    real = st.one_of(st.floats(-4, 4), hostile)
    unit = st.one_of(st.floats(0, 1), hostile)
    small = st.one_of(st.integers(-2, SIZE + 2), hostile)
    mask = st.one_of(st.integers(0, 0xFF), st.integers(-2**40, 2**40), hostile)
    flag = st.one_of(st.booleans(), hostile)
    table = {
        "enable": [enums], "disable": [enums], "depth_func": [enums], "cull_face": [enums],
        "front_face": [enums], "matrix_mode": [enums], "depth_mask": [flag],
        "color_mask": [flag] * 4, "stencil_func": [enums, mask, mask],
        "stencil_op": [enums] * 3, "stencil_mask": [mask], "blend_func": [enums] * 2,
        "blend_color": [unit] * 4, "clear_color": [unit] * 4, "clear_depth": [unit],
        "clear_stencil": [mask], "clear": [st.one_of(st.integers(0, 0x4500), hostile)],
        "scissor": [small] * 4, "viewport": [small] * 4, "depth_range": [unit] * 2,
        "polygon_offset": [real] * 2, "color": [unit] * 4, "load_identity": [],
        "push_matrix": [], "pop_matrix": [], "translate": [real] * 3,
        "rotate": [real] * 4, "scale": [real] * 3, "frustum": [real] * 6,
        "ortho": [real] * 6, "perspective": [real] * 4,
        "mult_matrix": [st.one_of(st.lists(real, min_size=16, max_size=16), hostile)],
    }
    return st.one_of(*(st.tuples(st.just(name), st.tuples(*args))
                       for name, args in table.items()))


def triangles_mesh():
    """A few triangles in clip space (positions with w), coordinates from tiny to huge,
    degenerate ones included, with colours."""
    coordinate = st.one_of(st.floats(-2, 2), st.sampled_from([0.0, 1e-300, -1e-30, 1e30,
                                                               -1e30, 1e-8]))
    vertex = st.tuples(coordinate, coordinate, coordinate,
                       st.one_of(st.floats(-1, 3), st.just(1.0), st.just(1e-12)))
    return st.lists(vertex, min_size=3, max_size=12).map(
        lambda vs: {"positions": np.array(vs[:len(vs) // 3 * 3]),
                    "triangles": np.arange(len(vs) // 3 * 3).reshape(-1, 3),
                    "colors": np.linspace(0, 1, len(vs) // 3 * 12).reshape(-1, 4)})


def identity_vertex(attributes, uniforms):
    """Positions are already clip coordinates (w included), so the fuzz reaches w <= 0."""
    return sp.VertexOutput(attributes["position"], {"color": attributes["color"]})


@sp.fragment_program(varyings={"color": 4})
def passthrough(color):
    return color[0], color[1], color[2], color[3]


def attempt(call, *args) -> bool:
    """Call; True if it worked, False if it refused as it must (a named error)."""
    try:
        call(*args)
        return True
    except (ValueError, TypeError) as error:
        assert NAMED.match(str(error)), f"unnamed error from {call.__name__}{args}: {error}"
        COUNTS["refused"] += 1
        return False


def buffers(ctx: sp.Context) -> tuple[np.ndarray, ...]:
    """Colour, depth and stencil, bottom row first as the state's boxes are."""
    return ctx.read_pixels()[::-1], ctx.read_depth()[::-1], ctx.read_stencil()[::-1]


def check_draw_obeys_gl(ctx: sp.Context, before, after) -> None:
    """What GL's rules say a draw cannot change: pixels outside the viewport and the
    scissor box, masked colour channels, depth without the depth test or its mask,
    stencil without the stencil test and the bits its write mask protects; under
    depth test LESS or LEQUAL with writes, depth only decreases."""
    state = ctx.state_snapshot()
    ops = state.ops
    x0, y0, x1, y1 = state.bounds
    inside = np.zeros((SIZE, SIZE), dtype=bool)
    inside[y0:y1, x0:x1] = True
    (color0, depth0, stencil0), (color1, depth1, stencil1) = before, after
    for c in range(4):
        if not ops.color_mask[c]:
            np.testing.assert_array_equal(color1[..., c], color0[..., c])
    np.testing.assert_array_equal(color1[~inside], color0[~inside])
    if not (ops.depth_test and ops.depth_mask):
        np.testing.assert_array_equal(depth1, depth0)
    elif ops.depth_func in (sp.LESS, sp.LEQUAL):
        assert np.all(depth1 <= depth0)
    np.testing.assert_array_equal(depth1[~inside], depth0[~inside])
    if not ops.stencil_test:
        np.testing.assert_array_equal(stencil1, stencil0)
    protected = ~np.uint8(ops.stencil_write_mask)
    np.testing.assert_array_equal(stencil1 & protected, stencil0 & protected)
    np.testing.assert_array_equal(stencil1[~inside], stencil0[~inside])


def run_sequence(sequence, meshes) -> None:
    ctx = sp.Context(SIZE, SIZE)
    program = sp.Program(identity_vertex, passthrough)
    for (name, args), mesh in zip(sequence, meshes, strict=False):
        attempt(getattr(ctx, name), *args)
        before = buffers(ctx)
        if attempt(ctx.draw, mesh, program):
            COUNTS["draws"] += 1
            check_draw_obeys_gl(ctx, before, buffers(ctx))


sequences = st.lists(calls(), min_size=1, max_size=12)
mesh_lists = st.lists(triangles_mesh(), min_size=12, max_size=12)


@FAST
@given(sequences, mesh_lists)
def test_call_sequences_refuse_by_name_and_draw_by_gl_s_rules(sequence, meshes):
    run_sequence(sequence, meshes)


@pytest.mark.fuzz
@settings(FAST, max_examples=LONG // 5, derandomize=False)
@given(sequences, mesh_lists)
def test_long_call_sequences(sequence, meshes):
    run_sequence(sequence, meshes)


# -- meshes of every dtype and layout ----------------------------------------------------
DTYPES = [np.int8, np.uint8, np.int32, np.uint64, np.float16, np.float32, np.float64,
          np.bool_, np.complex64, object]


@st.composite
def raw_meshes(draw):
    """A dict mesh whose arrays have any dtype, shape, memory order and values."""
    n = draw(st.integers(0, 7))
    def array(rows, columns):
        dtype = draw(st.sampled_from(DTYPES))
        values = draw(st.lists(st.one_of(st.floats(-3, 3), st.sampled_from(
            [np.nan, np.inf, -1.0, 1e308, 7.0])), min_size=rows * columns,
            max_size=rows * columns))
        shaped = np.array(values, dtype=float).reshape(rows, columns)
        with np.errstate(all="ignore"):
            shaped = shaped.astype(dtype)
        return np.asfortranarray(shaped) if draw(st.booleans()) else shaped[:, ::-1][:, ::-1]
    mesh = {"positions": array(n, draw(st.sampled_from([2, 3, 4]))),
            "triangles": array(draw(st.integers(0, 4)), draw(st.sampled_from([2, 3])))}
    for name, width in (("normals", 3), ("texcoords", 2), ("colors", 4)):
        if draw(st.booleans()):
            mesh[name] = array(draw(st.sampled_from([n, n + 1])), width)
    return mesh


def draw_raw_mesh(mesh) -> None:
    ctx = sp.Context(SIZE, SIZE)
    ctx.enable(sp.LIGHTING)
    ctx.enable(sp.LIGHT0)
    if attempt(ctx.draw, mesh):
        COUNTS["draws"] += 1


@FAST
@given(raw_meshes())
def test_meshes_of_any_dtype_and_layout_are_drawn_or_refused_by_name(mesh):
    draw_raw_mesh(mesh)


@pytest.mark.fuzz
@settings(FAST, max_examples=LONG // 10, derandomize=False)
@given(raw_meshes())
def test_long_meshes(mesh):
    draw_raw_mesh(mesh)


# -- users' fragment programs ---------------------------------------------------------
PROGRAM = """
@sp.fragment_program(varyings={{"color": 4}}, uniforms=("arr",))
def program_{k}(color, arr):
    i = int(color[0] * {scale}) + {offset}
    if color[1] > {threshold}:
        {statement}
    return arr[i] / {divisor}, {green}, color[2], 1.0
"""
STATEMENTS = ["raise ValueError('no')", "i = i // 0", "i = -i", "i = i * 1000003",
              "arr = arr[::-1]", "i = 2"]


@st.composite
def program_sources(draw, k: int) -> str:
    return PROGRAM.format(
        k=k, scale=draw(st.sampled_from([0, 2, 3, 1000, 10**7])),
        offset=draw(st.integers(-10**7, 10**7) | st.integers(-4, 4)),
        threshold=draw(st.floats(-1, 2)), statement=draw(st.sampled_from(STATEMENTS)),
        divisor=draw(st.sampled_from(["0.0", "1.0", "color[3]", "-0.0"])),
        green=draw(st.sampled_from(["0.5", "color[1]", "1.0 / 0.0", "i"])))


def run_programs(sources: list[str], folder: Path) -> None:
    """Draw each program in one fresh process: it must finish, each draw working or
    raising FragmentProgramError."""
    module = "import softpipe as sp\n" + "".join(sources)
    (folder / "fuzzed_programs.py").write_text(module)
    script = textwrap.dedent(f"""
        import numpy as np, softpipe as sp, fuzzed_programs
        from softpipe.errors import FragmentProgramError
        from tests.test_reliability import QUAD, color_vertex
        for k in range({len(sources)}):
            program = sp.Program(color_vertex, getattr(fuzzed_programs, f"program_{{k}}"))
            try:
                sp.Context(16, 16).draw(QUAD, program, {{"arr": np.arange(3.0)}})
                print("drawn")
            except FragmentProgramError as error:
                print("refused", str(error).splitlines()[0][:60])
        """)
    root = Path(sp.__file__).parents[1]
    result = subprocess.run([sys.executable, "-c", script], cwd=folder, capture_output=True,
                            text=True, timeout=60 + 30 * len(sources),
                            env={**os.environ, "PYTHONPATH": f"{folder}{os.pathsep}{root}"})
    assert result.returncode == 0, result.stderr[-2000:]
    lines = result.stdout.splitlines()
    assert len(lines) == len(sources) and all(
        line == "drawn" or line.startswith("refused fragment program") for line in lines)
    COUNTS["programs"] += len(sources)
    COUNTS["draws"] += len(sources)


def fuzz_programs(count: int, folder: Path, seed: int) -> None:
    @settings(max_examples=1, deadline=None, database=None, derandomize=True)
    @given(st.tuples(*(program_sources(k) for k in range(count))))
    def check(sources):
        run_programs(list(sources), folder)
    check._hypothesis_internal_use_seed = seed
    check()


@pytest.mark.slow
def test_user_programs_never_kill_the_interpreter(tmp_path):
    fuzz_programs(4, tmp_path, seed=1)


@pytest.mark.fuzz
def test_long_user_programs(tmp_path):
    fuzz_programs(100, tmp_path, seed=2)



# -- image files ----------------------------------------------------------------------
@st.composite
def damaged_images(draw) -> tuple[str, bytes]:
    """A small image file (PNG, JPEG, BMP or TIFF, 8 or 16 bits) whole, cut short, with
    bytes flipped, or replaced by noise."""
    import io

    import imageio.v3 as iio
    suffix = draw(st.sampled_from([".png", ".jpg", ".bmp", ".tif"]))
    shape = (draw(st.integers(1, 9)), draw(st.integers(1, 9)), draw(st.sampled_from([1, 3, 4])))
    deep = suffix == ".png" and shape[2] == 1 and draw(st.booleans())     # Pillow writes these
    dtype = np.uint16 if deep else np.uint8
    pixels = np.arange(np.prod(shape), dtype=np.uint64).reshape(shape).astype(dtype)
    if suffix in (".jpg", ".bmp") and shape[2] == 4:
        pixels = pixels[..., :3]
    buffer = io.BytesIO()
    iio.imwrite(buffer, pixels.squeeze(-1) if shape[2] == 1 else pixels, extension=suffix,
                plugin="pillow")
    data = bytearray(buffer.getvalue())
    damage = draw(st.sampled_from(["none", "cut", "flip", "noise"]))
    if damage == "cut":
        data = data[:draw(st.integers(0, len(data)))]
    elif damage == "flip":
        for at in draw(st.lists(st.integers(0, len(data) - 1), min_size=1, max_size=8)):
            data[at] ^= draw(st.integers(1, 255))
    elif damage == "noise":
        data = bytearray(draw(st.binary(max_size=200)))
    return suffix, bytes(data)


@FAST
@given(damaged_images())
def test_damaged_image_files_load_or_are_refused_by_path(tmp_path_factory, image):
    load_image(tmp_path_factory, image)


@pytest.mark.fuzz
@settings(FAST, max_examples=LONG // 20, derandomize=False)
@given(damaged_images())
def test_long_images(tmp_path_factory, image):
    load_image(tmp_path_factory, image)


def load_image(tmp_path_factory, image: tuple[str, bytes]) -> None:
    from softpipe.textures import load_decal
    suffix, data = image
    path = tmp_path_factory.mktemp("img") / f"image{suffix}"
    path.write_bytes(data)
    try:
        texture = load_decal(path)
    except ValueError as error:
        assert str(error).startswith("path: ") and str(path) in str(error), str(error)
        COUNTS["refused"] += 1
    else:
        assert texture.width >= 1
