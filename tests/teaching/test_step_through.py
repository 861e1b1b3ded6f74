"""Step-through recordings (softpipe.teaching.Recorder) of the planar-mirror listing, and
the pictures of their buffers."""


import imageio.v3 as iio
import numpy as np
import pytest

import softpipe as sp
from softpipe.lecture import mirror
from softpipe.teaching import (
    Recorder,
    depth_image,
    save_strip,
    snapshot_strip,
    stencil_image,
)
from softpipe.teaching.buffer_images import STENCIL_PALETTE
from tests.conftest import mirror_replay

SIZE = (96, 72)


@pytest.fixture(scope="module")
def recorded():
    return mirror_replay(Recorder(sp.Context(*SIZE)))


def test_every_call_of_the_listing_is_a_step(recorded):
    names = [step.name for step in recorded.steps]
    assert names[:3] == ["clear_color", "clear_stencil", "clear"]
    assert names.count("draw") == 4 and names[-1] == "draw"
    assert [s.index for s in recorded.steps] == list(range(len(names)))
    assert str(recorded.steps[2]) == (
        "2 clear(COLOR_BUFFER_BIT | DEPTH_BUFFER_BIT | STENCIL_BUFFER_BIT)")
    calls = [step.call for step in recorded.steps]
    assert "stencil_func(EQUAL, 1, 4294967295)" in calls
    assert "color_mask(False, False, False, False)" in calls
    assert "blend_func(SRC_ALPHA, ONE_MINUS_SRC_ALPHA)" in calls
    assert "draw(<Mesh>)" in calls and "scale(1.0, -1.0, 1.0)" in calls


def test_snapshots_match_the_same_calls_run_separately(recorded):
    for step in recorded.steps:
        ctx = sp.Context(*SIZE)
        recorded.replay(ctx, stop=step.index + 1)
        assert np.array_equal(step.color, ctx.read_pixels()), step
        assert np.array_equal(step.depth, ctx.read_depth()), step
        assert np.array_equal(step.stencil, ctx.read_stencil()), step
    final = mirror_replay(sp.Context(*SIZE))
    assert np.array_equal(recorded.steps[-1].color, final.read_pixels())


def test_state_calls_share_the_previous_snapshot_and_snapshots_are_read_only(recorded):
    steps = recorded.steps
    for before, step in zip(steps, steps[1:], strict=False):
        shared = step.color is before.color
        assert shared == (step.name not in sp.Context.BUFFER_WRITES), step
    with pytest.raises(ValueError):
        steps[-1].color[0, 0, 0] = 1


def test_snapshots_only_after_chosen_calls():
    rec = mirror_replay(Recorder(sp.Context(*SIZE), snapshot={"draw"}))
    assert [s.name for s in rec.steps if s.color is not None] == ["draw"] * 4
    assert rec.steps[0].color is None and rec.steps[0].depth is None
    off = Recorder(sp.Context(*SIZE), snapshot=lambda step: step.index == 2)
    mirror.set_up_view(off)
    assert [s.index for s in off.steps if s.stencil is not None] == [2]
    with pytest.raises(TypeError, match="snapshot"):
        Recorder(sp.Context(4, 4), snapshot="draw")


def test_the_recorder_passes_everything_else_through():
    rec = Recorder(sp.Context(*SIZE))
    assert rec.width == SIZE[0] and rec.framebuffer is rec.context.framebuffer
    rec.enable(sp.LIGHTING)
    assert rec.is_enabled(sp.LIGHTING) and rec.context.is_enabled(sp.LIGHTING)
    assert [s.call for s in rec.steps] == ["enable(LIGHTING)", "is_enabled(LIGHTING)"]
    assert rec.is_enabled.__doc__ == sp.Context.is_enabled.__doc__


def test_strip_of_the_mirror_listing(recorded, tmp_path):
    draws = [s for s in recorded.steps if s.name == "draw"]
    strip = snapshot_strip(draws)
    width, height = SIZE
    assert strip.shape == (3 * height + 2 * 4, 4 * width + 3 * 4, 3)
    first = strip[:height, :width]
    assert np.array_equal(first, draws[0].color[..., :3])
    stencil_row = strip[2 * (height + 4):, :width]
    assert np.array_equal(stencil_row, stencil_image(draws[0].stencil))
    path = tmp_path / "steps.png"
    save_strip(path, draws, buffers=("color", "stencil"), gap=0)
    assert iio.imread(path).shape == (2 * height, 4 * width, 3)
    with pytest.raises(ValueError, match="buffers"):
        snapshot_strip(draws, buffers=("normal",))
    with pytest.raises(ValueError, match="steps"):
        snapshot_strip(Recorder(sp.Context(2, 2), snapshot=False).steps)


def test_depth_and_stencil_pictures():
    depth = np.array([[0.5, 0.75], [1.0, 1.0]], dtype=np.float32)
    grey = depth_image(depth)
    assert grey.shape == (2, 2, 3) and grey[0, 0, 0] == 0 and grey[1, 1, 0] == 255
    assert grey[0, 1, 0] == 128 and np.all(grey[..., 0] == grey[..., 2])
    assert np.all(depth_image(np.ones((2, 2))) == 255)
    assert depth_image(depth, window=(0.0, 1.0))[0, 0, 0] == 128
    stencil = np.array([[0, 1], [2, 255]], dtype=np.uint8)
    picture = stencil_image(stencil)
    assert np.all(picture[0, 0] == 0)
    assert len({tuple(STENCIL_PALETTE[v]) for v in range(8)}) == 8
    with pytest.raises(ValueError, match="stencil"):
        stencil_image(stencil.astype(np.int32))
    with pytest.raises(ValueError, match="depth"):
        depth_image(np.ones(3))
