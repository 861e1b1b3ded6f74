"""Showing images: ``show()`` displays one PNG inside a Jupyter kernel and does nothing
elsewhere (a script, a terminal, no IPython); a Context (or a Recorder standing in for
one) shows as its colour buffer."""

import subprocess
import sys
import types

import imageio.v3 as iio
import numpy as np
import pytest

import softpipe as sp
from softpipe.teaching import Recorder
from softpipe.teaching.display import in_kernel, show

IPython = pytest.importorskip("IPython")


@pytest.fixture
def kernel(monkeypatch):
    """A stand-in kernel: get_ipython() has a kernel; what display() gets is collected."""
    shown = []
    monkeypatch.setattr(IPython, "get_ipython", lambda: types.SimpleNamespace(kernel=object()))
    monkeypatch.setattr(IPython.display, "display", shown.append)
    return shown


def test_show_displays_one_png_of_the_row_in_a_kernel(kernel, capsys):
    assert in_kernel()
    red, blue = np.zeros((2, 3, 3)), np.zeros((4, 2, 3), dtype=np.uint8)
    red[..., 0], blue[..., 2] = 1.0, 255
    show(red, blue, titles=["red", "blue"], scale=1, gap=1)
    assert capsys.readouterr().out == "red  |  blue\n"
    (image,) = kernel
    picture = iio.imread(image.data)
    assert picture.shape == (4, 6, 3)
    np.testing.assert_array_equal(picture[2:, :3], np.full((2, 3, 3), [255, 0, 0]))
    np.testing.assert_array_equal(picture[:2, :3], np.full((2, 3, 3), 255))   # white above
    np.testing.assert_array_equal(picture[:, 4:], np.full((4, 2, 3), [0, 0, 255]))


def test_show_does_nothing_outside_a_kernel(monkeypatch, capsys):
    shown = []
    monkeypatch.setattr(IPython, "get_ipython", lambda: None)          # a plain script
    monkeypatch.setattr(IPython.display, "display", shown.append)
    show(np.zeros((2, 2)), titles=["nothing"])
    monkeypatch.setattr(IPython, "get_ipython", lambda: types.SimpleNamespace())  # terminal
    show(np.zeros((2, 2)))
    assert not shown and capsys.readouterr().out == ""


def test_show_does_nothing_without_ipython(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "IPython", None)               # import fails
    assert not in_kernel()
    show(np.zeros((2, 2)), titles=["nothing"])
    assert capsys.readouterr().out == ""


def test_show_prints_nothing_in_a_plain_script():
    script = "import numpy as np; from softpipe.teaching.display import show; show(np.ones((2, 2)))"
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            check=True)
    assert result.stdout == ""


def test_show_checks_its_arguments_outside_a_kernel_too(monkeypatch):
    monkeypatch.setattr(IPython, "get_ipython", lambda: None)
    with pytest.raises(ValueError, match="titles"):
        show(np.zeros((2, 2)), titles=["a", "b"])
    with pytest.raises(ValueError, match="image"):
        show(np.zeros((2, 2, 2)))


def context_png(ctx) -> np.ndarray:
    return iio.imread(ctx._repr_png_())


def test_a_context_shows_its_colour_buffer_top_row_first():
    ctx = sp.Context(6, 4)
    ctx.clear_color(1.0, 0.5, 0.25, 0.5)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    ctx.scissor(0, 0, 6, 1)                           # GL row 0: the image's bottom row
    ctx.enable(sp.SCISSOR_TEST)
    ctx.clear_color(0.0, 0.0, 1.0, 1.0)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    picture = context_png(ctx)
    assert picture.shape == (4, 6, 3)
    np.testing.assert_array_equal(picture[:3], np.full((3, 6, 3), [255, 128, 64]))
    np.testing.assert_array_equal(picture[3], np.full((6, 3), [0, 0, 255]))
    np.testing.assert_array_equal(picture, ctx.read_pixels()[..., :3])


def test_an_hdr_context_shows_clamped():
    ctx = sp.Context(3, 2, hdr=True)
    ctx.clear_color(4.0, 0.5, -1.0, 1.0)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    np.testing.assert_array_equal(context_png(ctx), np.full((2, 3, 3), [255, 128, 0]))


def test_a_multisample_context_shows_the_resolve():
    ctx = sp.Context(8, 8, samples=4)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    triangle = sp.Mesh(np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [-1.0, 1.0, 0.0]]),
                       np.array([[0, 1, 2]]))
    ctx.draw(triangle)                                  # white, edge through the diagonal
    picture = context_png(ctx)
    np.testing.assert_array_equal(picture, ctx.read_pixels()[..., :3])
    edge = picture[..., 0][(picture[..., 0] > 0) & (picture[..., 0] < 255)]
    assert edge.size > 0                                # partly covered: resolved greys


def test_a_recorder_shows_its_context_without_recording_a_call():
    rec = Recorder(sp.Context(2, 2))
    rec.clear_color(0.0, 1.0, 0.0, 1.0)
    rec.clear(sp.COLOR_BUFFER_BIT)
    np.testing.assert_array_equal(context_png(rec), np.full((2, 2, 3), [0, 255, 0]))
    assert [step.name for step in rec.steps] == ["clear_color", "clear"]
