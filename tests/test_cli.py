"""The command lines respect the user: every output path is checked before any work
(exit 2, one line, nothing written), files are written whole, ``--version``, ``--help``
in plain text, a notice while compiling and a progress bar, animations as GIF, WebP,
APNG and MP4, and ``--mesh`` refused by a demo that cannot draw it."""

import importlib.util
import io
import logging
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import softpipe as sp
from softpipe import bench, cli, demo
from softpipe.report import __main__ as report
from softpipe.report import output
from tests.conftest import refused

ROOT = Path(__file__).parents[1]


@pytest.fixture
def flat_demo(monkeypatch):
    """A demo of one colour per frame: a clear, nothing to compile."""
    def flat(ctx, frame):
        ctx.clear_color(frame.phase, 0.5, 1.0 - frame.phase, 1.0)
        ctx.clear(sp.COLOR_BUFFER_BIT)
    monkeypatch.setitem(demo.DEMOS, "flat", demo.Demo("one colour per frame", flat, (64, 48)))
    return flat


# -- output paths, checked before any work ----------------------------------------------

def _bad_outputs(tmp_path):
    """(--out, words its one-line error names) for each kind of bad path."""
    (tmp_path / "folder.png").mkdir()
    (tmp_path / "taken-depth.png").mkdir()
    return [
        (["--out", str(tmp_path / "missing" / "x.png")], ("--out", "no folder")),
        (["--out", str(tmp_path / "folder.png")], ("--out", "is a folder")),
        (["--out", str(tmp_path / "noextension")], ("--out", ".png")),
        (["--out", str(tmp_path / "x.txt")], ("--out", ".png")),
        (["--out", "/proc/x.png"], ("--out", "cannot write in /proc")),
        (["--out", str(tmp_path / "x.png"), "--frames", "2"], ("--out", ".apng", ".webp")),
        (["--out", str(tmp_path / "x.gif")], ("--out", ".png")),
        (["--out", str(tmp_path / "taken.png"), "--buffers"], ("taken-depth.png", "folder")),
        (["--out", str(tmp_path / "x.mp4"), "--frames", "2", "--size", "15x16"],
         ("--size", "even")),
    ]


def test_demo_refuses_every_bad_output_path_before_any_work(tmp_path, capsys, no_rendering):
    """Defect: a bad --out (missing folder, a folder, no extension) crashed with a
    traceback after the whole render. Now exit 2 with one line, and nothing written."""
    cases = _bad_outputs(tmp_path)
    before = sorted(tmp_path.iterdir())
    for argv, words in cases:
        if "x.mp4" in argv[1] and not importlib.util.find_spec("imageio_ffmpeg"):
            words = ("--out", "softpipe[mp4]")
        refused(demo.main, ["lit", *argv], capsys, *words)
    assert sorted(tmp_path.iterdir()) == before


def test_demo_names_what_a_format_needs_when_it_is_missing(tmp_path, capsys, no_rendering,
                                                           monkeypatch):
    from PIL import features
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)           # not installed
    refused(demo.main, ["lit", "--frames", "2", "--out", str(tmp_path / "a.mp4")], capsys,
            "MP4 needs imageio-ffmpeg", "pip install 'softpipe[mp4]'")
    monkeypatch.setattr(features, "check", lambda feature: feature != "webp")
    refused(demo.main, ["lit", "--frames", "2", "--out", str(tmp_path / "a.webp")], capsys,
            "WebP needs", "libwebp")
    assert list(tmp_path.iterdir()) == []


@pytest.fixture
def no_report(monkeypatch):
    calls = []
    monkeypatch.setattr(report, "write_report", lambda *args: calls.append(args) or 0)
    return calls


def test_report_refuses_bad_output_folders_before_any_work(tmp_path, capsys, no_report):
    (tmp_path / "a-file").write_text("")
    for out, words in ((tmp_path / "a-file", ("--out", "is a file")),
                       (tmp_path / "missing" / "r", ("--out", "no folder")),
                       ("/proc/r", ("--out", "cannot write in /proc"))):
        refused(report.main, ["--out", str(out)], capsys, *words)
    assert no_report == [] and [p.name for p in tmp_path.iterdir()] == ["a-file"]
    assert report.main(["--out", str(tmp_path / "new")]) == 0           # made: one level
    assert (tmp_path / "new").is_dir()


@pytest.mark.slow                                    # fresh Python processes
@pytest.mark.parametrize("argv", [
    ["-m", "softpipe.demo", "mirror", "--out", "missing/x.png"],
    ["-m", "softpipe.demo", "mirror", "--out", "folder"],
    ["-m", "softpipe.demo", "mirror", "--out", "x"],
    ["-m", "softpipe.demo", "mirror", "--frames", "2", "--out", "x.png"],
    ["-m", "softpipe.demo", "bump", "--mesh", "ball.obj"],
    ["-m", "softpipe.report", "--out", "a-file"],
])
def test_the_commands_exit_2_with_one_line_and_write_nothing(argv, tmp_path):
    (tmp_path / "folder").mkdir()
    (tmp_path / "a-file").write_text("")
    (tmp_path / "ball.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    before = sorted(tmp_path.iterdir())
    result = subprocess.run([sys.executable, *argv], cwd=tmp_path, capture_output=True,
                            text=True, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert result.returncode == 2, result.stderr
    errors = [line for line in result.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1 and result.stderr.endswith(errors[0] + "\n"), result.stderr
    assert "Traceback" not in result.stderr and sorted(tmp_path.iterdir()) == before


def test_a_file_is_replaced_whole_or_left_as_it_was(tmp_path):
    path = tmp_path / "table.csv"
    path.write_text("old")
    with pytest.raises(KeyboardInterrupt), cli.replaced_at_end(path) as temporary:
        assert temporary.parent == tmp_path and temporary.suffix == ".csv"
        temporary.write_text("half")
        raise KeyboardInterrupt
    assert [p.name for p in tmp_path.iterdir()] == ["table.csv"] and path.read_text() == "old"
    with cli.replaced_at_end(path) as temporary:
        temporary.write_text("new")
        assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["table.csv"] and path.read_text() == "new"


def test_the_reports_files_are_written_whole(tmp_path, monkeypatch):
    """Defect: the report wrote its PNGs, CSV, JSON and Markdown in place: a Ctrl-C left
    half a file. An image interrupted in the middle leaves nothing."""
    import imageio.v3 as iio

    def interrupted(path, image):
        open(path, "wb").write(b"\x89PNG half")
        raise KeyboardInterrupt
    monkeypatch.setattr(iio, "imwrite", interrupted)
    with pytest.raises(KeyboardInterrupt):
        output.write_image(tmp_path / "x-reference.png", np.zeros((4, 4, 3)))
    assert list(tmp_path.iterdir()) == []
    output.write_json(tmp_path / "report.json", {"psnr": float("inf")})
    assert (tmp_path / "report.json").read_text() == '{\n  "psnr": null\n}\n'


# -- --version and --help ---------------------------------------------------------------

MAINS = {"demo": demo.main, "report": report.main, "bench": bench.main}


@pytest.mark.parametrize("name", list(MAINS))
def test_version_says_softpipes(name, capsys):
    with pytest.raises(SystemExit) as exit_:
        MAINS[name](["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out == f"softpipe {sp.__version__}\n"


RST = re.compile(r"``|:[a-z]+(:[a-z]+)?:`")


@pytest.mark.parametrize("name", list(MAINS))
def test_help_is_plain_text(name, capsys):
    """Defect: --help showed the module docstrings' raw RST (``literal``, :func:`x`)."""
    module = {"demo": demo, "report": report, "bench": bench}[name]
    assert RST.search(module.__doc__)                 # what there is to turn into text
    with pytest.raises(SystemExit):
        MAINS[name](["--help"])
    text = capsys.readouterr().out
    assert not RST.search(text), RST.search(text)
    assert f"python -m softpipe.{name}" in text


@pytest.mark.parametrize("argv0, prog", [("/venv/bin/softpipe-demo", "softpipe-demo"),
                                         ("/src/softpipe/demo.py", "python -m softpipe.demo"),
                                         ("/venv/bin/softpipe", "python -m softpipe.demo")])
def test_usage_names_the_command_the_user_typed(argv0, prog, monkeypatch):
    monkeypatch.setattr(sys, "argv", [argv0])
    assert cli.parser_for("python -m softpipe.demo", "").prog == prog


def test_plain_text_shows_what_sphinx_shows():
    assert cli.plain_text("``a`` :func:`b` :mod:`~softpipe.compile_cache` "
                          ":data:`softpipe.animation.WRITERS` :doc:`the page <x/y>` "
                          ":py:class:`C`") == \
        "a b compile_cache softpipe.animation.WRITERS the page C"


# -- the compiling notice and the progress bar ------------------------------------------

@pytest.fixture
def fresh_notice():
    """softpipe's logger without a compiling notice, before and after the test."""
    log = logging.getLogger("softpipe")
    level = log.level

    def remove():
        for handler in [h for h in log.handlers if isinstance(h, cli._CompilingNotice)]:
            log.removeHandler(handler)
    remove()
    yield
    remove()
    log.setLevel(level)


def test_a_cold_cache_is_announced_at_once(fresh_notice, monkeypatch):
    monkeypatch.setattr(cli, "compiled_loops", set)               # nothing compiled yet
    stream = io.StringIO()
    cli.announce_compiling(stream=stream)
    cli.announce_compiling(stream=stream)
    logging.getLogger("softpipe").info("softpipe: compiling the fragment loop of x")
    assert stream.getvalue() == cli.COMPILING + "\n"


def test_a_warm_cache_is_announced_when_a_new_loop_compiles(fresh_notice, monkeypatch):
    monkeypatch.setattr(cli, "compiled_loops", lambda: {"softpipe_loop_x"})
    stream = io.StringIO()
    cli.announce_compiling(stream=stream)
    log = logging.getLogger("softpipe")
    log.info("softpipe: reading the cache")
    assert stream.getvalue() == ""
    log.info("softpipe: compiling the fragment loop of y")
    log.info("softpipe: compiling the fragment loop of z")
    assert stream.getvalue() == cli.COMPILING + "\n"


def test_quiet_announces_nothing(fresh_notice, monkeypatch):
    monkeypatch.setattr(cli, "compiled_loops", set)
    stream = io.StringIO()
    cli.announce_compiling(quiet=True, stream=stream)
    logging.getLogger("softpipe").info("softpipe: compiling the fragment loop of x")
    assert stream.getvalue() == ""


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_the_progress_bar_draws_on_a_terminal_only():
    terminal, pipe = _Terminal(), io.StringIO()
    for stream in (terminal, pipe, _Terminal()):
        bar = cli.Progress(4, stream, quiet=stream is not terminal and stream is not pipe)
        for k in range(1, 5):
            bar.show(k, "frames")
        bar.close()
        assert stream.getvalue() == "" or stream is terminal
    lines = terminal.getvalue().split("\r")[1:]
    assert len(lines) == 4 and lines[0].startswith("[#######.") and "s left" in lines[0]
    assert lines[-1].startswith("[" + "#" * 30 + "] 4.0/4 frames") and lines[-1].endswith("\n")


def test_frames_show_the_bar_on_a_terminal(tmp_path, flat_demo, monkeypatch, capsys):
    for quiet, bars in ((False, 3), (True, 0)):
        monkeypatch.setattr(sys, "stderr", _Terminal())
        argv = ["flat", "--size", "8x8", "--frames", "3", "--out", str(tmp_path / "a.gif")]
        assert demo.main(argv + ["--quiet"] * quiet) == 0
        assert sys.stderr.getvalue().count("frames") == bars


# -- animations -------------------------------------------------------------------------

def _decoded(path) -> list[np.ndarray]:
    if path.suffix == ".mp4":
        import imageio_ffmpeg
        reader = imageio_ffmpeg.read_frames(str(path))
        width, height = next(reader)["size"]
        return [np.frombuffer(data, np.uint8).reshape(height, width, 3) for data in reader]
    with Image.open(path) as animation:
        frames = []
        for k in range(animation.n_frames):
            animation.seek(k)
            frames.append(np.asarray(animation.convert("RGB")))
        return frames


def _require_mp4() -> None:
    if importlib.util.find_spec("imageio_ffmpeg") is None:
        if os.environ.get("CI"):
            pytest.fail("CI is set, so MP4 must be tested: pip install -e '.[mp4]'")
        pytest.skip("imageio-ffmpeg (the extra mp4) is not installed")


@pytest.mark.parametrize("suffix", [".gif", ".webp", ".apng", ".mp4"])
def test_each_format_holds_the_frames(suffix, tmp_path, capsys):
    """--frames 4 of the mirror at 64x48: the right count and size, and each frame
    against the PNG of that frame: WebP and APNG exact, GIF's palette within 48/255,
    MP4 (lossy, 4:2:0 chroma at edges) 3/255 off on average."""
    if suffix == ".mp4":
        _require_mp4()
    out = tmp_path / f"turn{suffix}"
    assert demo.main(["mirror", "--size", "64x48", "--frames", "4", "--out", str(out)]) == 0
    frames = _decoded(out)
    assert len(frames) == 4 and all(f.shape == (48, 64, 3) for f in frames)
    for k, frame in enumerate(frames):
        ctx = sp.Context(64, 48)
        demo.DEMOS["mirror"].draw(ctx, demo.Frame(None, k / 4))
        error = np.abs(frame.astype(int) - ctx.read_pixels()[..., :3])
        bound = {".gif": error.max() <= 48, ".webp": error.max() == 0,
                 ".apng": error.max() == 0, ".mp4": error.mean() < 4}[suffix]
        assert bound, (k, error.max(), error.mean())


def test_writers_refuse_frames_of_another_shape(tmp_path):
    from softpipe.animation import WRITERS
    for suffix in (".gif", ".webp", ".apng"):
        with pytest.raises(ValueError, match="^frame: expected 4x3"), \
                WRITERS[suffix](tmp_path / f"a{suffix}", 80) as writer:
            writer.append(np.zeros((3, 4, 3), np.uint8))
            writer.append(np.zeros((4, 4, 3), np.uint8))
        with pytest.raises(ValueError, match="uint8"), \
                WRITERS[suffix](tmp_path / f"b{suffix}", 80) as writer:
            writer.append(np.zeros((3, 4, 3)))


# -- --mesh where a demo cannot draw it --------------------------------------------------

def test_bump_refuses_a_mesh_and_says_why(tmp_path, capsys, no_rendering):
    """Defect: ``bump --mesh`` drew the wall and ignored the mesh without a word."""
    path = tmp_path / "ball.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    refused(demo.main, ["bump", "--mesh", str(path)], capsys, "--mesh", "bump",
            "tangent space")
    assert [name for name, entry in demo.DEMOS.items() if entry.no_mesh] == ["bump"]


@pytest.mark.parametrize("script", ["mirror", "shadow"])
def test_the_example_scripts_check_their_out_too(script, tmp_path, capsys, no_rendering):
    spec = importlib.util.spec_from_file_location(f"example_{script}",
                                                  ROOT / "examples" / f"{script}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    refused(module.main, ["--out", str(tmp_path / "missing" / "x.png")], capsys, "no folder")
    refused(module.main, ["--out", str(tmp_path / "x.gif")], capsys, ".png")
    assert list(tmp_path.iterdir()) == []
