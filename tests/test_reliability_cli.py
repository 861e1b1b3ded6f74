"""Resources and command-line limits: read-back memory, animations streamed to their GIF,
the report's bounded arguments, the demos at tiny sizes and meshes of huge coordinates.
Each test names the defect it guards against; none renders anything large (limits are
tested by their checks, before any work)."""

import subprocess
import sys
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image

import softpipe as sp
from softpipe import demo
from softpipe.report import __main__ as report
from tests.conftest import refused

MiB = 2**20


def _cleared(width: int, height: int, hdr: bool, samples: int) -> sp.Context:
    ctx = sp.Context(width, height, hdr=hdr, samples=samples)
    ctx.clear_color(0.2, 0.5, 1.5 if hdr else 0.9, 1.0)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    return ctx


@pytest.mark.parametrize("samples", [1, 4])
@pytest.mark.parametrize("hdr", [False, True])
@pytest.mark.parametrize("read", ["read_pixels", "read_pixels_float"])
def test_read_back_needs_the_image_and_a_few_mib_not_copies_of_the_buffer(read, hdr, samples):
    """Defect: reading back a 16384^2 frame peaked at 10.4 GB (14.5 GB HDR), float
    copies of the whole buffer (astype, / 255, nan_to_num, clip, * 255, rint, the flip).
    Now the image it returns plus at most three blocks of rows of 4 MiB (at 2048^2 the
    extra was 2 to 13 times the RGBA8 image before: 32 to 208 MiB)."""
    ctx = _cleared(2048, 2048, hdr, samples)
    getattr(ctx, read)()                                  # compiles the resolve once
    tracemalloc.start()
    try:
        image = getattr(ctx, read)()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak <= image.nbytes + 12 * MiB, f"{peak / MiB:.1f} MiB for {image.nbytes / MiB} MiB"


def _old_unorm8(values):
    """The read-back's conversion before it went by blocks (the values must not change)."""
    return np.rint(np.clip(np.nan_to_num(values), 0.0, 1.0) * 255.0).astype(np.uint8)


@pytest.mark.parametrize("samples", [1, 4])
@pytest.mark.parametrize("hdr", [False, True])
def test_read_back_by_blocks_gives_the_values_of_the_whole_image(hdr, samples, monkeypatch):
    """Guard for the defect above: blocks of 7 rows and a ragged last one (100 rows)
    read back exactly what the whole-image formulas gave, NaN, infinities and negative
    HDR values included."""
    from softpipe.pipeline import device
    monkeypatch.setattr(device, "READ_BLOCK_PIXELS", 7 * 37)
    ctx = sp.Context(37, 100, hdr=hdr, samples=samples)
    rng = np.random.default_rng(5)
    color = ctx.framebuffer.color
    if hdr:
        color[...] = rng.normal(0.5, 1.0, color.shape)
        color.flat[::97], color.flat[1::89], color.flat[2::83] = np.nan, np.inf, -np.inf
    else:
        color[...] = rng.integers(0, 256, color.shape)
    with np.errstate(invalid="ignore"):                 # inf + -inf in a pixel's samples
        resolved = ctx.framebuffer.resolved_color()[::-1]
        expected = _old_unorm8(resolved) if hdr else resolved
        np.testing.assert_array_equal(ctx.read_pixels(), expected)
        expected = resolved if hdr else resolved.astype(np.float32) / 255.0
        np.testing.assert_array_equal(ctx.read_pixels_float(), expected)


# -- animations -------------------------------------------------------------------------

def _flat(ctx: sp.Context, frame: demo.Frame) -> None:
    """One colour per frame (a clear, no draw: nothing to compile)."""
    ctx.clear_color(frame.phase, 0.5, 1.0 - frame.phase, 1.0)
    ctx.clear(sp.COLOR_BUFFER_BIT)


PEAKS = """
import sys, tracemalloc
from softpipe import demo
from tests.test_reliability_cli import _flat
demo.DEMOS["flat"] = demo.Demo("one colour per frame", _flat, (64, 48))
folder, suffix = sys.argv[1], sys.argv[2]
for name, frames in (("warm", 2), ("few", 4), ("many", 40)):
    tracemalloc.start()
    argv = ["flat", "--size", "128x128", "--frames", str(frames),
            "--out", f"{folder}/{name}{suffix}"]
    assert demo.main(argv) == 0
    print("peak", name, tracemalloc.get_traced_memory()[1])
    tracemalloc.stop()
"""
"""Peak traced memory of the flat demo's animations, in a fresh interpreter: tracemalloc
counts every thread's allocations, and threads left by other tests (a Dask client's, say)
made the in-process measurement flaky."""


@pytest.mark.parametrize("suffix", [".gif", ".webp", ".apng"])
def test_demo_frames_stream_to_the_file_instead_of_piling_up(suffix, tmp_path):
    """Defect: ``--frames 360 --size 16384x16384`` kept every frame in a list, then
    stacked them into one more copy, before writing the GIF (and Pillow's WebP and APNG
    writers keep every frame too). Now each frame goes to the file as it is drawn: 40
    frames peak where 4 do (one frame is 48 KiB here)."""
    run = subprocess.run([sys.executable, "-c", PEAKS, str(tmp_path), suffix],
                         cwd=Path(__file__).parent.parent, capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stderr
    peaks = {name: int(value) for word, name, value in
             (line.split() for line in run.stdout.splitlines() if line.startswith("peak "))
             if word == "peak"}
    few, many = peaks["few"], peaks["many"]
    assert many - few < 4 * 128 * 128 * 3, f"{(many - few) / MiB:.2f} MiB more for 40 frames"
    with Image.open(tmp_path / f"many{suffix}") as animation:
        assert animation.n_frames == 40 and animation.size == (128, 128)
        animation.seek(39)
        animation.load()
        assert animation.info["duration"] == 80 and animation.info["loop"] == 0
        red = animation.convert("RGB").getpixel((5, 5))
        assert red[0] > 200                                           # phase 39/40: red
        if suffix != ".gif":                                          # lossless: exact
            ctx = sp.Context(8, 8)
            _flat(ctx, demo.Frame(phase=39 / 40))
            assert red == tuple(ctx.read_pixels()[5, 5, :3])


def test_identical_frames_are_one_frame_of_their_summed_time(tmp_path, monkeypatch, capsys):
    """Guard: the streamed GIF keeps what Pillow did with a buffer that does not change
    (the stencil of a turning figure): consecutive identical frames become one frame of
    their summed duration."""
    def still(ctx, frame):
        _flat(ctx, demo.Frame(phase=0.0 if frame.phase < 0.5 else 1.0))
    monkeypatch.setitem(demo.DEMOS, "still", demo.Demo("two colours", still))
    for suffix in (".gif", ".webp", ".apng"):
        out = tmp_path / f"still{suffix}"
        assert demo.main(["still", "--size", "16x8", "--frames", "6", "--out", str(out)]) == 0
        durations = []
        with Image.open(out) as animation:
            for k in range(animation.n_frames):
                animation.seek(k)
                animation.load()
                durations.append(animation.info["duration"])
        assert durations == [240, 240], suffix


class _Stop(Exception):
    pass


@pytest.mark.parametrize("suffix", [".gif", ".webp", ".apng"])
@pytest.mark.parametrize("error", [_Stop, KeyboardInterrupt])
def test_a_run_that_fails_leaves_no_partial_file(tmp_path, monkeypatch, error, suffix):
    """Guard: the animation is written to a temporary file next to ``--out`` and renamed
    at the end, so an error or Ctrl-C in frame 3 leaves the old file and nothing else."""
    def failing(ctx, frame):
        _flat(ctx, frame)
        if frame.phase >= 0.3:
            raise error()
    monkeypatch.setitem(demo.DEMOS, "failing", demo.Demo("fails in frame 3", failing))
    out = tmp_path / f"anim{suffix}"
    out.write_bytes(b"the previous run's")
    with pytest.raises(error):
        demo.main(["failing", "--size", "16x16", "--frames", "10", "--buffers",
                   "--out", str(out)])
    assert [p.name for p in tmp_path.iterdir()] == [out.name]
    assert out.read_bytes() == b"the previous run's"


@pytest.mark.parametrize("argv", [
    ["lit", "--frames", "360", "--size", "16384x16384"],
    ["mirror", "--frames", "5", "--size", "16384x16384"],
    ["mirror", "--frames", "360", "--size", "2048x2048"],
])
def test_demo_refuses_animations_beyond_its_pixel_bound(argv, capsys, no_rendering):
    """Defect: nothing bounded frames x width x height: 360 frames of 16384^2 (97 G
    pixels) would have run for days. The bound is 2^30 pixels in all (4 frames of
    16384^2, 360 of 1726^2), stated in --help."""
    refused(demo.main, argv, capsys, "--frames", "2^30")


def test_demo_states_its_bounds_in_help(capsys):
    with pytest.raises(SystemExit):
        demo.main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "2^30" in text and "1e+10" in text


def test_demo_refuses_a_framebuffer_beyond_memory_before_work(capsys, monkeypatch,
                                                             no_rendering):
    """Defect: ``--samples 16 --size 16384x16384`` (36 GiB of framebuffer) went on to
    load and draw until the Context refused it with a traceback. Now exit 2 first."""
    monkeypatch.setattr(demo, "physical_memory", lambda: 8 * 2**30)
    refused(demo.main, ["lit", "--size", "16384x16384", "--samples", "16"], capsys,
             "GiB", "--samples")


def test_demo_accepts_the_largest_still_image(monkeypatch, tmp_path, no_rendering):
    """The bounds leave one 16384^2 frame at one sample allowed where memory allows it:
    the checks pass and the run reaches the Context (refused here, by the fixture)."""
    monkeypatch.setattr(demo, "physical_memory", lambda: 64 * 2**30)
    with pytest.raises(AssertionError, match="a Context was made"):
        demo.main(["lit", "--size", "16384x16384", "--out", str(tmp_path / "big.png")])


# -- the report's arguments -------------------------------------------------------------

@pytest.fixture
def no_report(monkeypatch):
    """Record the arguments a report would run with instead of running it."""
    calls = []
    monkeypatch.setattr(report, "write_report", lambda *args: calls.append(args) or 0)
    return calls


@pytest.mark.parametrize("repeat", ["101", "1000000000"])
def test_report_refuses_a_repeat_above_100(repeat, tmp_path, capsys, no_report):
    """Defect: ``--repeat`` had no upper bound (10^9 timed runs per variant)."""
    refused(report.main, ["--repeat", repeat, "--out", str(tmp_path)], capsys,
             "--repeat", "100")
    assert no_report == []


@pytest.mark.parametrize("size", ["1x1", "63x256", "256x63", "8x8"])
def test_report_refuses_sizes_too_small_to_score(size, tmp_path, capsys, no_report):
    """Defect: ``--size 1x1`` scored 55 of 62 rows RMSE 0, PSNR inf (no pixel to score)
    without a word. Below 64 pixels a side the scores stop meaning anything."""
    refused(report.main, ["--size", size, "--out", str(tmp_path)], capsys, "--size", "64")
    assert no_report == []


def test_report_accepts_its_bounds(tmp_path, no_report, capsys):
    assert report.main(["--size", "64x64", "--repeat", "100", "--out", str(tmp_path)]) == 0
    assert no_report[0][1:3] == ((64, 64), 100)
    with pytest.raises(SystemExit):
        report.main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "5..100" in text and "64" in text


# -- the demos at tiny sizes ------------------------------------------------------------

@pytest.mark.parametrize("size", ["1x1", "1x7", "7x1"])
@pytest.mark.parametrize("name", list(demo.DEMOS))
def test_every_demo_draws_at_any_accepted_size(name, size, tmp_path, capsys):
    """Defect: ``latlong --size 1x7`` crashed: its left half was a viewport 0 wide."""
    out = tmp_path / f"{name}.png"
    assert demo.main([name, "--size", size, "--out", str(out)]) == 0
    width, height = (int(v) for v in size.split("x"))
    with Image.open(out) as image:
        assert image.size == (width, height)


# -- meshes of huge or non-finite coordinates -------------------------------------------

def _obj(path, *vertices) -> str:
    path.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in vertices) + "f 1 2 3\n")
    return str(path)


@pytest.mark.parametrize("huge", ["1e308", "1e11"])
def test_demo_refuses_a_mesh_of_coordinates_beyond_1e10(huge, tmp_path, capsys, no_rendering):
    """Defect: a --mesh with vertices at +-1e308 overflowed in the fit-to-size scaling
    (a traceback); and already from 9.2e10 trimesh's loading merges distinct vertices
    (it rounds them to a 1e-8 grid in 64-bit integers). Exit 2, naming --mesh."""
    path = _obj(tmp_path / "huge.obj", (f"-{huge}", f"-{huge}", 0), (huge, f"-{huge}", 0),
                (0, huge, huge))
    refused(demo.main, ["lit", "--mesh", path], capsys, "--mesh", "1e+10")


@pytest.mark.parametrize("bad", ["inf", "nan"])
def test_demo_refuses_a_mesh_of_non_finite_coordinates(bad, tmp_path, capsys, no_rendering):
    """Guard: trimesh drops the triangles with a non-finite vertex; with none left the
    mesh is refused, exit 2 naming --mesh."""
    path = _obj(tmp_path / "bad.obj", (0, 0, 0), (1, 0, 0), (bad, 1, 0))
    refused(demo.main, ["lit", "--mesh", path], capsys, "--mesh")


def test_place_fits_a_model_of_huge_finite_coordinates():
    """Defect: place() computed the extents (max - min = 2e308) and the centre in
    floating point that overflows: NaN positions. Now they are exact to rounding."""
    model = trimesh.Trimesh([[-1e308, -1e308, -1e308], [1e308, -1e308, -1e308],
                             [0.0, 1e308, 1e308]], [[0, 1, 2]], process=False)
    mesh = demo.place(model, 1.2, centre=(0.0, 1.0, 0.0))
    low, high = mesh.positions.min(axis=0), mesh.positions.max(axis=0)
    np.testing.assert_allclose(high - low, [1.2, 1.2, 1.2])
    np.testing.assert_allclose((low + high) / 2, [0.0, 1.0, 0.0], atol=1e-12)
    assert np.isfinite(mesh.normals).all()


def test_place_refuses_a_model_of_non_finite_coordinates():
    model = trimesh.Trimesh([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [np.inf, 1.0, 0.0]],
                            [[0, 1, 2]], process=False)
    with pytest.raises(ValueError, match="^model: "):
        demo.place(model, 1.2)
