"""What a user's own program, machine and patience do to a draw: a fragment program that
reads out of bounds or raises, uniforms it must not write, processes forked after a
draw, a compile cache that is stale, corrupted or read-only, Ctrl-C in a long draw and
the memory of binning (docs/reliability.md). Each test reproduces a failure that softpipe
once had."""

from __future__ import annotations

import inspect
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import softpipe as sp
from softpipe.errors import CacheWarning, FragmentProgramError
from softpipe.pipeline import raster

QUAD = sp.Mesh(np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0.0]]),
               np.array([[0, 1, 2], [0, 2, 3]]),
               colors=np.array([[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1], [1, 1, 1, 1.0]]))


BLUE_QUAD = sp.Mesh(QUAD.positions, QUAD.triangles, colors=np.tile([0.0, 0.2, 1.0, 1.0], (4, 1)))
"""The quad in colours below raises_on_red's threshold: it draws."""


def color_vertex(attributes, uniforms):
    return sp.VertexOutput(attributes["position"] @ uniforms["modelViewProj"].T,
                           {"color": attributes["color"]})


@sp.fragment_program(varyings={"color": 4}, uniforms=("arr",))
def far_past(color, arr):
    return arr[10_000_000], color[1], color[2], 1.0


@sp.fragment_program(varyings={"color": 4}, uniforms={"arr": (3,)})
def just_past(color, arr):
    return arr[3], color[1], color[2], 1.0


@sp.fragment_program(varyings={"color": 4})
def raises_on_red(color):
    if color[0] > 0.5:
        raise ValueError("too red")
    return color[0], color[1], color[2], 1.0


@sp.fragment_program(varyings={"color": 4})
def divides_by_zero(color):
    return 1.0 / 0.0, 7 // 0, color[2], 1.0


@sp.fragment_program()
def no_arguments():
    return 0.25, 0.5, 0.75, 1.0


@sp.fragment_program(varyings={"color": 4})
def three_values(color):
    return color[0], color[1], color[2]


@sp.fragment_program(varyings={"color": 4}, uniforms=("arr",))
def writes_uniform(color, arr):
    arr[0] = 5.0
    return color[0], color[1], color[2], 1.0


def cleared_context(size: int = 64) -> sp.Context:
    ctx = sp.Context(size, size)
    ctx.clear_color(0.2, 0.4, 0.6, 1.0)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    return ctx


# -- a user's fragment program ---------------------------------------------------------
@pytest.mark.parametrize("fragment", [far_past, just_past], ids=["far", "just"])
def test_an_index_past_a_uniform_is_an_error_not_a_crash_or_garbage(fragment):
    """arr[10_000_000] of a 3-element uniform killed the interpreter (exit 139); arr[3]
    with the shape declared read whatever lay beyond it. Now both are bounds-checked."""
    ctx = cleared_context()
    before = ctx.read_pixels()
    with pytest.raises(FragmentProgramError, match=rf"{fragment.name} raised IndexError") as info:
        ctx.draw(QUAD, sp.Program(color_vertex, fragment), {"arr": np.arange(3.0)})
    assert isinstance(info.value.__cause__, IndexError)
    np.testing.assert_array_equal(ctx.read_pixels(), before)


def test_an_exception_in_a_program_names_it_and_leaves_the_frame_as_it_was():
    """A ``raise`` in a fragment program surfaced as "SystemError: ... returned a result
    with an exception set" with 32 of 4,096 pixels drawn."""
    ctx = cleared_context()
    before = ctx.read_pixels()
    with pytest.raises(FragmentProgramError, match=r"raises_on_red raised ValueError: too red "
                                                   r"at pixel \(\d+, \d+\)"):
        ctx.draw(QUAD, sp.Program(color_vertex, raises_on_red))
    np.testing.assert_array_equal(ctx.read_pixels(), before)
    ctx.draw(QUAD, sp.Program(color_vertex, divides_by_zero))   # the context still draws


@pytest.mark.parametrize("variant", ["4 samples", "traced", "depth and stencil"])
def test_a_failing_program_is_undone_in_every_loop_variant(variant):
    """The multisample rows, the traced loop and the tests' buffers take the same path."""
    ctx = sp.Context(64, 64, samples=4 if variant == "4 samples" else 1)
    ctx.clear_color(0.2, 0.4, 0.6, 1.0)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT | sp.STENCIL_BUFFER_BIT)
    if variant == "traced":
        ctx.trace_pixels([(10, 10), (40, 50)])
    if variant == "depth and stencil":
        ctx.enable(sp.DEPTH_TEST)
        ctx.enable(sp.STENCIL_TEST)
        ctx.stencil_op(sp.REPLACE, sp.REPLACE, sp.REPLACE)
        ctx.stencil_func(sp.ALWAYS, 7, 0xFF)
    before = [ctx.read_samples(buffer) for buffer in ("color", "depth", "stencil")]
    with pytest.raises(FragmentProgramError, match="too red"):
        ctx.draw(QUAD, sp.Program(color_vertex, raises_on_red))
    for buffer, values in zip(("color", "depth", "stencil"), before, strict=True):
        np.testing.assert_array_equal(ctx.read_samples(buffer), values)


def test_checked_false_compiles_a_program_as_softpipe_s_own_with_the_same_image():
    """The opt-out for a debugged program: the same pixels, no checks."""
    fast = sp.fragment_program(varyings={"color": 4}, checked=False)(raises_on_red.function)
    assert raises_on_red.checked and not fast.checked
    images = []
    for fragment in (raises_on_red, fast):
        ctx = cleared_context()
        ctx.draw(BLUE_QUAD,
                 sp.Program(color_vertex, fragment))
        images.append(ctx.read_pixels())
    np.testing.assert_array_equal(*images)
    with pytest.raises(TypeError, match="checked: expected True, False or None"):
        sp.fragment_program(varyings={"color": 4}, checked="yes")(raises_on_red.function)


def test_a_checked_program_without_arguments_draws():
    ctx = cleared_context(8)
    ctx.draw(QUAD, sp.Program(color_vertex, no_arguments))
    assert tuple(ctx.read_pixels()[4, 4]) == (64, 128, 191, 255)


def test_division_by_zero_follows_ieee_as_glsl_does():
    """1.0 / 0.0 is +inf (clamped to 1 in the colour buffer) and 7 // 0 is 0 (GLSL leaves
    both undefined; softpipe's programs use NumPy's error model): no exception."""
    ctx = cleared_context()
    ctx.draw(QUAD, sp.Program(color_vertex, divides_by_zero))
    red, green = ctx.read_pixels()[32, 32, :2]
    assert (red, green) == (255, 0)


def test_a_wrong_return_type_is_named_in_a_few_lines():
    """A program returning three values failed with 20-40 lines of Numba typing errors
    that did not name the program."""
    with pytest.raises(FragmentProgramError) as info:
        cleared_context().draw(QUAD, sp.Program(color_vertex, three_values))
    message = str(info.value)
    assert "three_values" in message and "returns 3 values" in message
    assert "test_reliability.py" in message and len(message.splitlines()) == 1


def test_a_program_cannot_write_into_the_callers_uniform():
    """A fragment program writing to a uniform wrote into the caller's array."""
    arr = np.arange(3.0)
    with pytest.raises(FragmentProgramError, match="writes_uniform.*readonly"):
        cleared_context().draw(QUAD, sp.Program(color_vertex, writes_uniform), {"arr": arr})
    np.testing.assert_array_equal(arr, [0.0, 1.0, 2.0])


@pytest.mark.parametrize(("value", "error", "says"), [
    ("1.5", TypeError, "real number"), ([[1.0, 2.0], [3.0]], TypeError, "real numbers"),
    (np.complex128(1 + 2j), TypeError, "real number"), (True, TypeError, "real number")])
def test_uniform_values_that_are_not_real_arrays_are_refused_by_name(value, error, says):
    program = sp.Program(color_vertex, far_past)
    with pytest.raises(error, match=rf"uniforms\['arr'\]: .*{says}"):
        cleared_context().draw(QUAD, program, {"arr": value})


def test_a_user_uniform_cannot_override_a_built_in():
    """A user's "modelViewProj" silently replaced the GL state's matrix for the vertex
    program only."""
    with pytest.raises(ValueError, match=r"uniforms\['modelViewProj'\]: is a built-in"):
        cleared_context().draw(QUAD, uniforms={"modelViewProj": np.eye(4)})


def test_a_new_program_object_with_the_same_code_reuses_the_compiled_loop():
    """Every new FragmentProgram object compiled its loop again (4-5 s, ~8 MB kept)."""
    again = sp.fragment_program(varyings={"color": 4})(raises_on_red.function)
    features = raster.loop_features(sp.Context(4, 4).ops, hdr=False)
    assert raster.fragment_loop(again, features) is raster.fragment_loop(raises_on_red,
                                                                         features)


# -- bounded binning ------------------------------------------------------------------
def test_batched_binning_and_split_tile_work_draw_the_same_image(monkeypatch):
    """Binning held 8 bytes per triangle and tile at once (5 GB for 10k full-screen
    triangles at 16384^2); now at most BIN_LIMIT entries, in order-preserving batches,
    and the loop is called on groups of tiles. A tiny limit must change nothing."""
    def frame():
        ctx = sp.Context(200, 150)
        ctx.enable(sp.DEPTH_TEST)
        ctx.enable(sp.BLEND)
        ctx.blend_func(sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA)
        rng = np.random.default_rng(5)
        positions = rng.uniform(-1.2, 1.2, (300, 3))
        colors = rng.uniform(0, 1, (300, 4))
        ctx.draw(sp.Mesh(positions, np.arange(300).reshape(100, 3), colors=colors))
        return ctx.read_pixels()

    reference = frame()
    monkeypatch.setattr(raster, "BIN_LIMIT", 7)
    monkeypatch.setattr(raster, "WORK_LIMIT", 500)
    np.testing.assert_array_equal(frame(), reference)


def test_binning_stops_at_its_limit():
    bbox = np.array([[0, 0, 255, 255]] * 10, dtype=np.int64)        # 16 tiles each
    start, tris, work, following = raster.bin_triangles(bbox, 0, 40, 64, 4, 4)
    assert following == 2 and len(tris) == 32 and work.sum() == 2 * 256 * 256
    start, tris, work, following = raster.bin_triangles(bbox, 9, 1, 64, 4, 4)
    assert following == 10 and len(tris) == 16           # one triangle even beyond it


# -- processes ------------------------------------------------------------------------
def run_python(code: str, cwd: Path, timeout: float = 600, **env) -> subprocess.CompletedProcess:
    """Run ``code`` as the script ``cwd / "script.py"`` (a file, so that the "spawn" and
    "forkserver" start methods can import its functions), softpipe's tree importable."""
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(cwd), str(Path(sp.__file__).parents[1])]), **env}
    script = cwd / "script.py"
    script.write_text(textwrap.dedent(code))
    return subprocess.run([sys.executable, str(script)], cwd=cwd, env=environment,
                          capture_output=True, text=True, timeout=timeout)


@pytest.mark.slow
def test_an_out_of_bounds_program_never_kills_the_interpreter(tmp_path):
    """The process survives arr[10_000_000] and reports it (it exited with 139)."""
    result = run_python("""
        import numpy as np, softpipe as sp
        from tests.test_reliability import QUAD, color_vertex, far_past
        try:
            sp.Context(64, 64).draw(QUAD, sp.Program(color_vertex, far_past),
                                    {"arr": np.arange(3.0)})
        except sp.errors.FragmentProgramError as error:
            print("refused:", error)
        """, tmp_path)
    assert result.returncode == 0, result.stderr
    assert "refused: fragment program far_past raised IndexError" in result.stdout


@pytest.mark.slow
def test_a_fork_after_a_draw_raises_a_clear_error_instead_of_hanging(tmp_path):
    """With Linux's default start method the pool's workers were killed ("fork() called
    from a process already using GNU OpenMP") and Pool.map never returned."""
    result = run_python("""
        import multiprocessing, softpipe as sp
        def work(size):
            sp.Context(size, size).draw({"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                                         "triangles": [[0, 1, 2]]})
            return size
        if __name__ == "__main__":
            work(8)
            try:
                with multiprocessing.get_context("fork").Pool(2) as pool:
                    print(pool.map(work, [4, 5]))
            except sp.errors.ForkedProcessError as error:
                print("refused:", error)
            with multiprocessing.get_context("forkserver").Pool(2) as pool:
                print(pool.map(work, [4, 5]))
        """, tmp_path, timeout=300)
    assert result.returncode == 0, result.stderr
    refused, drawn = result.stdout.strip().splitlines()
    assert refused.startswith("refused: this process was forked") and "forkserver" in refused
    assert drawn == "[4, 5]"


PROGRAM_MODULE = """
import softpipe as sp
from shades import shade

LEVEL = {level}


@sp.fragment_program(varyings={{"color": 4}})
def constant_red(color):
    return LEVEL * shade(1.0), 0.0, 0.0, 1.0
"""
HELPER_MODULE = """
from numba import njit


@njit(cache=True)
def shade(x):
    return {factor} * x
"""
DRAW = """
import warnings
warnings.simplefilter("always")
import numpy as np, softpipe as sp
from program import constant_red
from tests.test_reliability import QUAD, color_vertex
ctx = sp.Context(8, 8)
ctx.draw(QUAD, sp.Program(color_vertex, constant_red))
print(ctx.read_pixels()[4, 4, 0])
"""


def draw_red(folder: Path, cache: Path, **env) -> tuple[int, str]:
    result = run_python(DRAW, folder, SOFTPIPE_CACHE_DIR=str(cache), **env)
    assert result.returncode == 0, result.stderr
    return int(result.stdout.split()[-1]), result.stderr


def write_program(folder: Path, level: float = 0.5, factor: float = 1.0) -> None:
    (folder / "program.py").write_text(PROGRAM_MODULE.format(level=level))
    (folder / "shades.py").write_text(HELPER_MODULE.format(factor=factor))


@pytest.fixture(scope="module")
def warm_cache(tmp_path_factory) -> Path:
    """A compile cache in which the program of :func:`write_program` has drawn once: the
    tests copy it, so that only the loop (keyed by its folder) compiles again."""
    folder = tmp_path_factory.mktemp("warm")
    write_program(folder)
    assert draw_red(folder, folder / "cache")[0] == 128
    return folder / "cache"


@pytest.fixture
def user_program(tmp_path, warm_cache):
    """The program and helper modules in tmp_path (call it to rewrite them), and a copy
    of the warm cache at tmp_path / "cache"."""
    shutil.copytree(warm_cache, tmp_path / "cache", symlinks=True)
    write_program(tmp_path)
    return lambda **values: write_program(tmp_path, **values)


@pytest.mark.slow
def test_a_changed_module_constant_or_helper_is_never_served_stale(tmp_path, user_program):
    """The loop cache was keyed on the program's source alone: changing LEVEL, or the
    @njit helper it calls, still drew the old red in later processes."""
    cache = tmp_path / "cache"
    assert draw_red(tmp_path, cache)[0] == 128
    user_program(level=0.25)
    assert draw_red(tmp_path, cache)[0] == 64
    user_program(level=0.25, factor=2.0)
    assert draw_red(tmp_path, cache)[0] == 128


def cache_files(cache: Path) -> list[Path]:
    return sorted(path for path in cache.rglob("*")
                  if path.is_file() and path.suffix in (".nbi", ".nbc", ".py"))


@pytest.mark.slow
@pytest.mark.parametrize("damage", ["truncate", "garble", "delete"])
def test_a_damaged_cache_file_never_changes_an_image_or_stops_a_draw(tmp_path, user_program,
                                                                   damage):
    """A truncated or garbled .nbi, .nbc or generated loop broke every later process
    (EOFError, UnpicklingError, or a truncated loop that compiled and drew nothing)."""
    cache = tmp_path / "cache"
    assert draw_red(tmp_path, cache)[0] == 128
    files = [path for path in cache_files(cache)
             if "constant_red" in path.name or "raster" in path.name]
    assert {path.suffix for path in files} == {".nbi", ".nbc", ".py"}
    for path in files:
        data = path.read_bytes()
        if damage == "truncate":
            path.write_bytes(data[:len(data) // 2])
        elif damage == "garble":
            path.write_bytes(data[:40] + bytes(b ^ 0x5A for b in data[40:80]) + data[80:])
        else:
            path.unlink()
    red, warnings = draw_red(tmp_path, cache)
    assert red == 128
    if damage != "delete":
        assert "softpipe: compile cache file" in warnings and str(cache) in warnings
    red, warnings = draw_red(tmp_path, cache)                # rebuilt, and loads cleanly
    assert red == 128 and "softpipe:" not in warnings


@pytest.mark.slow
@pytest.mark.parametrize("fault", ["read-only", "parent is a file"])
def test_an_unwritable_cache_falls_back_with_one_warning(tmp_path, user_program, fault):
    """A read-only cache folder, or one below a file, made every draw fail."""
    if fault == "read-only":
        cache = tmp_path / "cache"              # the warm copy, made read-only
        for path in [cache, *cache.rglob("*")]:
            path.chmod(0o555 if path.is_dir() else 0o444)
        if os.access(cache, os.W_OK):           # root writes anyway: a read-only file system
            cache = Path("/proc")
    else:
        (tmp_path / "file").write_text("")
        cache = tmp_path / "file" / "cache"
    try:
        red, warnings = draw_red(tmp_path, cache)
    finally:
        copy = tmp_path / "cache"
        for path in [copy, *copy.rglob("*")] if copy.is_dir() else []:
            path.chmod(0o755)
    assert red == 128
    assert warnings.count("softpipe: cannot write the compile cache") == 1
    assert str(cache) in warnings


@sp.fragment_program(varyings={"color": 4})
def disk_full_green(color):
    return 0.0, 0.75, 0.0, 1.0


@sp.fragment_program(varyings={"color": 4})
def disk_full_blue(color):
    return 0.0, 0.0, 0.75, 1.0


@pytest.mark.parametrize(("fragment", "where"), [(disk_full_green, "loop file"),
                                                 (disk_full_blue, "Numba's files")])
def test_a_failing_cache_save_only_warns(tmp_path, monkeypatch, fragment, where):
    """A full disk (ENOSPC on every write) made the compile fail. Each program is drawn
    here only, so its loop is compiled here, into an empty cache."""
    import errno

    from numba.core import caching

    def full(*args):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(caching.IndexDataCacheFile, "_open_for_write", full)
    if where == "loop file":
        monkeypatch.setattr(os, "replace", full)
    monkeypatch.setenv("SOFTPIPE_CACHE_DIR", str(tmp_path))
    ctx = cleared_context(8)
    with pytest.warns(CacheWarning, match=f"could not be (saved|written).*{tmp_path}"):
        ctx.draw(QUAD, sp.Program(color_vertex, fragment))
    assert tuple(ctx.read_pixels()[4, 4, :3]) == ((0, 191, 0) if where == "loop file"
                                                  else (0, 0, 191))


LONG_DRAW = """
import signal, sys, time, numpy as np, softpipe as sp
# as from a terminal: a shell that starts a job in the background (CI) ignores SIGINT in it
signal.signal(signal.SIGINT, signal.default_int_handler)
rng = np.random.default_rng(1)
n = 600
depths = rng.uniform(-0.5, 0.5, n)
positions = np.concatenate([[[-3, -3, z], [3, -3, z], [0, 3, z]] for z in depths])
mesh = sp.Mesh(positions, np.arange(3 * n).reshape(n, 3))
ctx = sp.Context(4096, 4096)
ctx.enable(sp.BLEND)
ctx.blend_func(sp.ONE, sp.ONE)
ctx.draw(mesh.__class__(positions[:3], np.array([[0, 1, 2]])))     # compiled and warm
print("drawing", flush=True)
try:
    ctx.draw(mesh)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", time.perf_counter(), flush=True)
"""


@pytest.mark.slow
def test_ctrl_c_stops_a_long_draw_within_a_second(tmp_path):
    """Ctrl-C took effect only after the draw (27.6 s late): the loop is now called on
    groups of tiles of bounded work, and Python raises KeyboardInterrupt between them."""
    process = subprocess.Popen([sys.executable, "-c", LONG_DRAW], stdout=subprocess.PIPE,
                               text=True, env={**os.environ, "PYTHONPATH": str(
                                   Path(sp.__file__).parents[1])})
    assert process.stdout.readline().strip() == "drawing"
    time.sleep(1.0)
    sent = time.perf_counter()
    process.send_signal(signal.SIGINT)
    out, _ = process.communicate(timeout=120)
    word, *stamp = out.split()
    assert word == "interrupted", out
    assert float(stamp[0]) - sent < 1.0


def test_varyings_beyond_gl_s_component_limit_are_refused_before_compiling():
    """16 varyings of 16 components took 113 s to compile; GL guarantees 64 components."""
    def many(*args):
        return 0.0, 0.0, 0.0, 1.0
    names = [f"v{i}" for i in range(5)]
    many.__signature__ = inspect.Signature(
        [inspect.Parameter(name, inspect.Parameter.POSITIONAL_OR_KEYWORD) for name in names])
    with pytest.raises(ValueError, match="varyings: 80 components in all, more than "
                                         "MAX_VARYING_COMPONENTS = 64"):
        sp.fragment_program(varyings=dict.fromkeys(names, 16))(many)


def test_the_same_bytes_for_any_thread_count_and_from_threads_at_once():
    """Tiles own disjoint pixels and draw their triangles in order: one thread, two, and
    two Contexts drawn from two Python threads at once give identical images."""
    import threading

    import numba

    def frame():
        ctx = sp.Context(150, 100)
        ctx.enable(sp.BLEND)
        ctx.blend_func(sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA)
        rng = np.random.default_rng(9)
        ctx.draw(sp.Mesh(rng.uniform(-1.2, 1.2, (600, 3)), np.arange(600).reshape(200, 3),
                         colors=rng.uniform(0, 1, (600, 4))))
        return ctx.read_pixels()

    reference = frame()
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        np.testing.assert_array_equal(frame(), reference)
    finally:
        numba.set_num_threads(threads)
    images = [None, None]

    def draw(k):
        images[k] = frame()
    workers = [threading.Thread(target=draw, args=(k,)) for k in range(2)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    for image in images:
        np.testing.assert_array_equal(image, reference)
