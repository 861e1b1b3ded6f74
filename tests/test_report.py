"""python -m softpipe.report: one technique end to end at 64 x 64 (outputs exist and are
sane, no timing assertions), the references against their second computation, metrics,
and bad arguments."""

import csv
import json
import math

import numpy as np
import pytest

from softpipe.report import references as ref
from softpipe.report import techniques
from softpipe.report.__main__ import main
from softpipe.report.measure import measure
from softpipe.report.metrics import image_errors, iou, pareto_front
from softpipe.report.output import plot_available


@pytest.mark.slow                   # a whole report run
def test_one_technique_at_64x64_writes_sane_outputs(tmp_path, capsys):
    assert main(["envmap-resolution", "--size", "64x64", "--repeat", "5",
                 "--out", str(tmp_path)]) == 0
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["size"] == [64, 64] and report["repeat"] == 5
    (technique,) = report["techniques"]
    rows = technique["rows"]
    assert len(rows) >= 3
    for row in rows:
        assert row["runs"] == 5 and 0 < row["min_ms"] <= row["median_ms"] <= row["max_ms"]
        assert row["compile_s"] >= 0
        assert 0 < row["rmse"] < 0.5 and row["psnr"] > 6 and 0 <= row["share_off"] <= 1
    assert any(row["pareto"] for row in rows)
    with open(tmp_path / "report.csv") as stream:
        assert len(list(csv.DictReader(stream))) == len(rows)
    markdown = (tmp_path / "report.md").read_text()
    assert "cube map 32" in markdown and "| variant |" in markdown
    assert (tmp_path / "envmap-resolution-reference.png").stat().st_size > 0
    if plot_available():
        assert (tmp_path / "envmap-resolution.png").stat().st_size > 0
    else:
        assert "matplotlib is not installed" in markdown
    assert "cube map 1024" in capsys.readouterr().out


def test_mirror_sphere_reference_agrees_with_its_second_computation():
    """16 rays per pixel against 64, and float64 against float32 geometry, within the
    stated bound."""
    check = techniques.mirror_reference_check((64, 64))
    assert check["rmse"] <= techniques.MIRROR_REFERENCE_BOUND
    assert check["float32_rmse"] <= techniques.MIRROR_REFERENCE_BOUND


def test_plane_and_bump_references_agree_with_64_rays():
    size = (64, 64)
    plane = techniques.reference_check(lambda k: techniques.plane_reference(size, k),
                                       techniques.PLANE_REFERENCE_BOUND)
    bump = techniques.reference_check(lambda k: techniques.bump_reference(size, k),
                                      techniques.BUMP_REFERENCE_BOUND)
    assert plane["rmse"] <= plane["bound_rmse"]
    assert bump["rmse"] <= bump["bound_rmse"]


def test_sphere_reference_hits_where_the_sphere_is():
    camera = ref.Camera((0, 0, 3), (0, 0, 0), (0, 1, 0), 60.0, 33, 33)
    image = ref.sphere_image(camera, ref.mirror_shade)
    assert image[16, 16, 3] == 1.0 and image[0, 0, 3] == 0.0
    # the centre pixel looks straight back at the eye: the environment along +z
    expected = ref.environment(np.array([[0.0, 0.0, 1.0]]))[0]
    assert np.allclose(image[16, 16, :3], expected, atol=0.02)


def test_snell_and_fresnel():
    n = np.array([[0.0, 0.0, 1.0]])
    i = np.array([[np.sin(0.5), 0.0, -np.cos(0.5)]])
    t = ref.snell(i, n, 1 / 1.5)
    assert np.isclose(np.sin(0.5), 1.5 * np.hypot(t[0, 0], t[0, 1]))      # n1 sin = n2 sin
    assert np.isclose(ref.fresnel(np.array([[0.0, 0.0, -1.0]]), n, 1 / 1.5)[0, 0], 0.04)


def test_cast_finds_the_nearest_triangle():
    camera = ref.Camera((0, 0, 5), (0, 0, 0), (0, 1, 0), 40.0, 16, 16)
    square = np.array([[[-1, -1, 0], [1, -1, 0], [1, 1, 0]], [[-1, -1, 0], [1, 1, 0], [-1, 1, 0]]],
                      float)
    near = square + [0, 0, 1]
    eye = np.array(camera.eye)
    t, index = ref.cast(camera, 1, eye, eye + camera.window_rays(1),
                        np.concatenate([square, near]), (0.0, np.inf))
    assert set(np.unique(index[8, :])) >= {-1} and np.all(index[8, 7:9] >= 2)
    assert np.allclose(t[8, 8], 4.0, atol=0.01)


def test_box_filtered_waves_is_the_mean_over_the_footprint():
    waves = np.array([[0, 0.3, 5, 2, 0.4, 0]])
    uv, e_x, e_y = np.array([0.3, 0.7]), np.array([0.05, 0.01]), np.array([-0.02, 0.04])
    a, b = np.meshgrid((np.arange(200) + 0.5) / 200 - 0.5, (np.arange(200) + 0.5) / 200 - 0.5)
    points = uv + a[..., None] * e_x + b[..., None] * e_y
    brute = 0.5 + 0.3 * np.cos(2 * np.pi * (points @ [5, 2]) + 0.4)
    exact = ref.box_filtered_waves(uv, e_x, e_y, waves)[0]
    assert np.isclose(exact, brute.mean(), atol=1e-5)


def test_metrics():
    a = np.zeros((4, 4, 4))
    b = a.copy()
    b[0, 0, 0] = 0.5
    errors = image_errors(b, a)
    assert math.isclose(errors["rmse"], math.sqrt(0.25 / 48))
    assert errors["max_error"] == 0.5 and errors["share_off"] == 1 / 16
    assert image_errors(a, a)["psnr"] == math.inf
    assert iou(np.eye(3, dtype=bool), np.eye(3, dtype=bool)) == 1.0
    assert pareto_front([1, 2, 3, 1], [3, 2, 4, 3]) == [True, True, False, True]
    with pytest.raises(ValueError, match="mask"):
        image_errors(a, a, np.ones((4, 4)))


def test_measure_needs_five_runs():
    timing, result = measure(lambda: 7, 5)
    assert result == 7 and timing.runs == 5
    with pytest.raises(ValueError, match="repeat"):
        measure(lambda: 7, 4)


@pytest.mark.parametrize("argv, message", [
    (["no-such-technique"], "unknown technique"),
    (["--size", "0x64"], "sizes must lie"),
    (["--size", "64"], "expected WIDTHxHEIGHT"),
    (["--repeat", "4"], "at least 5"),
])
def test_bad_arguments_exit_with_2(argv, message, capsys, tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, "--out", str(tmp_path)])
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err


def test_multisampling_gains_at_least_6_db_on_the_mirror_spheres_silhouette():
    """4 samples against 1 on the pixels the ray-traced sphere covers in part, at the
    report's default 256 x 256 (measured 14.5 -> 21.3 dB)."""
    setup = techniques.TECHNIQUES["multisampling"].make((256, 256))
    one, four = (v for v in setup.variants if v.name in ("1 sample per pixel", "4x multisampled"))
    psnr = [image_errors(v.run()[0], setup.reference[0], setup.mask)["psnr"] for v in (one, four)]
    print(f"silhouette PSNR: 1 sample {psnr[0]:.1f} dB, 4 samples {psnr[1]:.1f} dB")
    assert setup.mask.sum() > 500
    assert psnr[1] - psnr[0] >= 6.0
