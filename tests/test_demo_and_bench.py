"""The command-line entry points keep working (no timing assertions here)."""

import subprocess
import sys

import imageio.v3 as iio
import numpy as np
import pytest
import trimesh

import softpipe as sp
from softpipe import bench, demo
from softpipe.teaching.buffer_images import STENCIL_PALETTE
from tests.conftest import require_gl


def test_demo_lit_writes_the_image_it_prints(tmp_path, capsys):
    out = tmp_path / "lit.png"
    assert demo.main(["lit", "--size", "96x64", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out.resolve())
    image = iio.imread(out)
    assert image.shape == (64, 96, 3)
    # the model (blue-ish torus) and the floor are both there, over the dark clear colour
    assert (image[..., 2] > image[..., 0] + 40).any()
    assert (image[..., :3].min(axis=-1) > 150).any()


@pytest.mark.slow                   # four fresh Python processes
def test_demo_rejects_bad_arguments_with_exit_code_2():
    for args in (["lit", "--size", "0x10"], ["nosuchdemo"], ["lit", "--mesh", "/no/such.obj"],
                 ["mirror", "--frames", "0"]):
        result = subprocess.run([sys.executable, "-m", "softpipe.demo", *args],
                                capture_output=True, text=True)
        assert result.returncode == 2, args
        assert "error" in result.stderr


def test_demo_list_names_every_demo(capsys):
    assert demo.main(["list"]) == 0
    listed = capsys.readouterr().out.split()
    assert {"lit", "mirror", "shadow"} <= set(demo.DEMOS)
    assert all(name in listed for name in demo.DEMOS)


@pytest.mark.parametrize("args", [["mirror", "--frames", "0"], ["shadow", "--frames", "-3"],
                                  ["mirror", "--frames", "two"], ["mirror", "--size", "64x"],
                                  ["mirror", "--frames", "2", "--out", "mirror.png"],
                                  ["mirror", "--samples", "3"], ["mirror", "--samples", "x"]])
def test_demo_rejects_bad_frames_sizes_and_samples_with_exit_code_2(args, capsys):
    with pytest.raises(SystemExit) as exit_:
        demo.main(args)
    assert exit_.value.code == 2
    assert "error" in capsys.readouterr().err


def test_demo_rejects_a_file_that_holds_no_mesh(tmp_path, capsys):
    bad = tmp_path / "broken.obj"
    bad.write_text("this is not a mesh\n")
    with pytest.raises(SystemExit) as exit_:
        demo.main(["mirror", "--mesh", str(bad)])
    assert exit_.value.code == 2
    assert "cannot load --mesh" in capsys.readouterr().err


def test_demo_mirror_writes_its_image_and_buffers_where_it_says(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)                     # the default --out: mirror.png here
    assert demo.main(["mirror", "--size", "160x120", "--buffers"]) == 0
    printed = capsys.readouterr().out.split()
    names = ["mirror.png", "mirror-depth.png", "mirror-stencil.png"]
    assert printed == [str((tmp_path / name).resolve()) for name in names]
    image, depth, stencil = (iio.imread(tmp_path / name) for name in names)
    assert image.shape == depth.shape == stencil.shape == (120, 160, 3)
    floor = np.all(stencil == STENCIL_PALETTE[1], axis=-1)      # stencil 1 where the floor is
    assert 3000 < floor.sum() < 120 * 160 and np.all(stencil[~floor] == STENCIL_PALETTE[0])
    assert (image[floor][:, 0] > image[floor][:, 2] + 20).mean() > 0.9   # the red floor
    assert np.all(depth[:3] == 255)                             # cleared depth: white
    assert depth[floor].max() < 255


def test_demo_samples_anti_alias_the_edges(tmp_path, capsys):
    """--samples 4: edge pixels change to mixtures of their neighbours' colours (within
    the range of the one-sample image's 3 x 3 neighbourhood); interiors stay."""
    images = []
    for samples in ("1", "4"):
        out = tmp_path / f"mirror{samples}.png"
        assert demo.main(["mirror", "--size", "160x120", "--samples", samples,
                          "--out", str(out)]) == 0
        images.append(iio.imread(out).astype(int))
    one, four = images
    assert np.abs(one - four).max() > 40                     # edges changed
    assert (np.abs(one - four).max(axis=-1) > 2).mean() < 0.1   # interiors did not
    padded = np.pad(one, ((1, 1), (1, 1), (0, 0)), mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, (3, 3), axis=(0, 1))
    low, high = windows.min(axis=(-2, -1)), windows.max(axis=(-2, -1))
    changed = np.abs(one - four).max(axis=-1) > 16
    between = ((four >= low - 2) & (four <= high + 2)).all(axis=-1)
    assert changed.sum() > 100 and between[changed].mean() > 0.95


def test_demo_frames_write_an_animated_gif_of_a_turning_figure(tmp_path, capsys):
    out = tmp_path / "turn.gif"
    assert demo.main(["mirror", "--size", "64x48", "--frames", "3", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out.resolve())
    frames = iio.imread(out)
    assert frames.shape == (3, 48, 64, 3)
    assert not np.array_equal(frames[0], frames[1])


def test_demo_mesh_replaces_the_model_in_every_demo_that_takes_one(tmp_path):
    """Every demo but bump draws the --mesh instead of its model (bump refuses it:
    tests/test_cli.py)."""
    path = tmp_path / "ball.ply"
    trimesh.creation.icosphere(subdivisions=2).export(path)
    model = demo.load_model(path)
    takers = [name for name, entry in demo.DEMOS.items() if entry.no_mesh is None]
    assert len(takers) == len(demo.DEMOS) - 1
    for name in takers:
        ours, default = sp.Context(96, 64), sp.Context(96, 64)
        demo.DEMOS[name].draw(ours, demo.Frame(model))
        demo.DEMOS[name].draw(default, demo.Frame())
        assert (np.abs(ours.read_pixels().astype(int) - default.read_pixels()) > 8).sum() > 100, \
            name


def test_place_scales_centres_and_stands_a_model_on_a_plane():
    box = trimesh.creation.box((2.0, 4.0, 1.0))
    box.apply_translation((5.0, 5.0, 5.0))
    mesh = demo.place(box, 1.6, bottom=0.05)
    low, high = mesh.positions.min(axis=0), mesh.positions.max(axis=0)
    np.testing.assert_allclose(high - low, [0.8, 1.6, 0.4])
    np.testing.assert_allclose([low[0] + high[0], low[1], low[2] + high[2]], [0, 0.05, 0],
                               atol=1e-12)
    assert mesh.colors is not None                               # uncoloured: given one
    turned = demo.turned(mesh, 90.0)
    np.testing.assert_allclose(turned.positions[:, 0], mesh.positions[:, 2], atol=1e-12)


def test_place_is_made_once_per_model_and_placement():
    """--frames asks for the same placement every frame: the same mesh comes back; another
    placement or another model is placed anew."""
    box = trimesh.creation.box((2.0, 4.0, 1.0))
    first = demo.place(box, 1.6, bottom=0.05)
    assert demo.place(box, 1.6, bottom=0.05) is first
    assert demo.place(box, 1.2) is not first
    other = trimesh.creation.box((1.0, 1.0, 1.0))
    assert np.ptp(demo.place(other, 1.6, bottom=0.05).positions[:, 0]) == pytest.approx(1.6)
    assert demo.place(box, 1.6, bottom=0.05) is not first          # memo of the latest only


@sp.fragment_program()
def announced_red():
    """A program no other test draws, so its loop is built in the test's own cache."""
    return (1.0, 0.0, 0.0, 1.0)


def clip_only(attributes, uniforms):
    return sp.VertexOutput(attributes["position"] @ uniforms["modelViewProj"].T, {})


@pytest.mark.slow
def test_a_cold_loop_says_that_it_compiles(tmp_path, monkeypatch, caplog):
    monkeypatch.setenv("SOFTPIPE_CACHE_DIR", str(tmp_path))
    ctx = sp.Context(16, 16)
    with caplog.at_level("INFO", logger="softpipe"):
        ctx.draw(sp.Mesh([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], [[0, 1, 2]]),
                 sp.Program(clip_only, announced_red))
    assert ctx.read_pixels()[8, 8, 0] == 255
    assert any("compiling the fragment loop of" in record.getMessage()
               for record in caplog.records)


def test_a_demo_is_registered_by_one_function_and_names_are_checked():
    @demo.demo("clear_only", "a cleared frame, for this test")
    def clear_only(ctx, frame):
        ctx.clear(sp.COLOR_BUFFER_BIT)
    try:
        assert demo.DEMOS["clear_only"].draw is clear_only
        for name in ("list", "clear_only", "no spaces", 3):
            with pytest.raises(ValueError, match="name"):
                demo.demo(name, "taken or invalid")
    finally:
        del demo.DEMOS["clear_only"]


def test_bench_measures_softpipe_and_llvmpipe_on_a_small_scene():
    mesh = sp.as_mesh(trimesh.creation.icosphere(subdivisions=1))
    ours = bench.time_softpipe((64, 48), mesh, repeat=3)
    assert set(ours) == {*bench.STAGES, "total", "peak_mib", "data_mib", "covered", "image"}
    assert all(np.isfinite(ours[name]) and ours[name] >= 0
               for name in (*bench.STAGES, "total", "peak_mib"))
    assert ours["total"] >= max(ours[name] for name in bench.STAGES)
    assert 0 < ours["covered"] < 64 * 48
    stored = sum(a.nbytes for a in (mesh.positions, mesh.triangles, mesh.normals))
    assert ours["data_mib"] * 2**20 == stored + 64 * 48 * (4 + 4)      # RGBA8 + depth
    theirs = bench.time_llvmpipe((64, 48), mesh, repeat=3)
    assert theirs is None or theirs["total"] > 0


@pytest.mark.slow
def test_every_bench_scene_draws_what_its_glsl_twin_draws():
    """The rows compare like with like: each scene's smallest mesh at 64x48 on softpipe
    and on llvmpipe gives the same picture (within 2/255 on 99 % of the pixels)."""
    require_gl()
    for scene in bench.scenes():
        mesh = scene.mesh(scene.levels[0])
        ours = bench.time_softpipe((64, 48), mesh, 3, scene)
        theirs = bench.time_llvmpipe((64, 48), mesh, 3, scene)
        assert ours["covered"] > 500, scene.name
        close = np.abs(ours["image"].astype(int) - theirs["image"]).max(axis=-1) <= 2
        assert close.mean() >= 0.99, (scene.name, close.mean())


def test_bench_times_the_mirror_replay_with_each_count_of_traced_pixels():
    traced = bench.time_tracing(repeat=1)
    assert list(traced) == list(bench.TRACED_PIXELS)
    assert all(np.isfinite(ms) and ms > 0 for ms in traced.values())
