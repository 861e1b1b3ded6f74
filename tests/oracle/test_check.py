"""The oracle's check: the perturbations, the classifier, the report and the command line
(``python -m softpipe.oracle check``; docs/oracle.md)."""

from __future__ import annotations

import json
import shutil

import imageio.v3 as iio
import numpy as np
import pytest

from softpipe.oracle import classify as oracle_classify
from softpipe.oracle.__main__ import main
from softpipe.oracle.classify import CLASSES, budget, classify, envelopes
from softpipe.oracle.perturb import (
    shifted,
    with_lod_bias,
    with_scaled_uniforms,
    with_uniform_offsets,
)
from softpipe.oracle.replay import render
from softpipe.oracle.report import summary_line
from softpipe.oracle.scenes import SCENES
from tests.conftest import refused, require_gl

NAMES = ["reflection-cube-per-vertex", "reflection-cube-per-fragment"]
"""The scenes the check is developed on (more join the suite; these stay)."""


@pytest.fixture(scope="module")
def scene():
    return SCENES["reflection-cube-per-fragment"]()


@pytest.fixture(scope="module")
def bounds(scene):
    return envelopes(scene)


@pytest.fixture(scope="module")
def export(tmp_path_factory):
    """An export of the two scenes."""
    folder = tmp_path_factory.mktemp("export") / "suite"
    assert main(["export", str(folder), "--scenes", *NAMES]) == 0
    return folder


def copy_images(export, folder):
    """The export's reference PNGs as a variant's image folder, DIR/<scene>.png."""
    folder.mkdir()
    for name in NAMES:
        shutil.copy(export / name / "reference.png", folder / f"{name}.png")
    return folder


def test_a_whole_pixel_shift_moves_the_picture_by_one_pixel(scene):
    reference = render(scene).rgb8.astype(int)
    moved = render(shifted(scene, 1.0, 0.0)).rgb8.astype(int)
    up = render(shifted(scene, 0.0, 1.0)).rgb8.astype(int)
    # right by one column; up by one row (row 0 is the top)
    right_off = (np.abs(moved[:, 1:] - reference[:, :-1]).max(axis=2) > 2).sum()
    up_off = (np.abs(up[:-1] - reference[1:]).max(axis=2) > 2).sum()
    assert (np.abs(moved - reference).max(axis=2) > 2).sum() > 500   # it did move
    assert right_off <= 5 and up_off <= 5


def test_the_uniform_perturbations_move_only_their_uniforms(scene):
    eye = np.array(scene.draws[0]["uniforms"]["eyePositionW"])
    moved = with_uniform_offsets(scene, 1, -1.0).draws[0]["uniforms"]
    assert moved["eyePositionW"] == pytest.approx(eye - [0, 1e-4 * np.linalg.norm(eye), 0])
    assert moved["reflectivity"] == scene.draws[0]["uniforms"]["reflectivity"]
    assert scene.draws[0]["uniforms"]["eyePositionW"] == eye.tolist()     # a copy
    assert with_scaled_uniforms(scene, 2.0).calls == scene.calls           # no etaRatio
    with pytest.raises(ValueError, match="axis"):
        with_uniform_offsets(scene, 3, 1.0)


def test_the_mip_class_needs_lod_bias_and_a_mipmapped_texture(scene):
    assert "mip-level" not in oracle_classify.perturbations(scene)     # nothing mipmapped
    assert "mip-level" in oracle_classify.perturbations(SCENES["mip-floor-linear"]())
    biased = with_lod_bias(scene, 0.06)
    for name, texture in scene.textures.items():
        assert biased.textures[name].lod_bias == pytest.approx(
            texture.lod_bias + (0.06 if texture.mipmapped else 0.0))


def test_the_reference_itself_passes_with_nothing_differing(scene, bounds):
    reference = render(scene).rgb8
    verdict = classify(reference, reference, bounds)
    assert verdict.passed and verdict.differing == 0 and verdict.max_diff == 0


def test_a_painted_region_fails_as_unexplained(scene, bounds):
    reference = render(scene).rgb8
    broken = reference.copy()
    broken[40:50, 30:50] = (255, 0, 0)
    verdict = classify(reference, broken, bounds)
    painted = (np.abs(broken.astype(int) - reference).max(axis=2) > 2)
    assert not verdict.passed
    assert verdict.unexplained == painted.sum() > verdict.budget == budget(96, 96) == 4
    assert (verdict.class_map[painted] == CLASSES.index("unexplained") + 1).all()


def test_a_variant_shifted_by_1_64_px_is_explained_by_coverage(scene, bounds):
    reference = render(scene)
    moved = render(shifted(scene, 1 / 64, 1 / 64)).rgb8
    verdict = classify(reference.rgb8, moved, bounds)
    assert verdict.passed and verdict.differing > 0 and verdict.counts["coverage"] > 0
    # the coverage pixels lie on the sphere's outline: next to a pixel of other coverage
    covered = np.pad(reference.coverage, 1, mode="edge")
    outline = np.zeros_like(reference.coverage)
    for dy, dx in ((0, 1), (2, 1), (1, 0), (1, 2)):
        outline |= covered[dy:dy + 96, dx:dx + 96] != reference.coverage
    assert outline[verdict.class_map == CLASSES.index("coverage") + 1].all()
    assert verdict.unexplained <= verdict.budget


def test_any_colour_at_the_zero_vector_lookup_is_undefined_and_nothing_else_is():
    """Under total internal reflection (etaRatio 1.3) Cg's refract gives T = 0, whose cube
    lookup GL leaves undefined: a variant that reads another colour there passes, those
    pixels classed ``undefined``; a painted square elsewhere stays unexplained. Without
    TIR (etaRatio < 1) the class does not exist."""
    tir = SCENES["refraction-tir-cg"]()
    bounds = envelopes(tir)
    reference = render(tir).rgb8
    undefined = (bounds.bounds["undefined"][0] < 0).any(axis=2)
    assert undefined.sum() > 1000                         # the TIR ring
    variant = reference.copy()
    variant[undefined] = (255, 0, 0)
    verdict = classify(reference, variant, bounds)
    assert verdict.passed and verdict.counts["undefined"] == undefined.sum()
    ys, xs = np.nonzero(~undefined & render(tir).coverage)
    y, x = ys[len(ys) // 2], xs[len(xs) // 2]            # an inner pixel with T != 0
    variant[y - 2:y + 3, x - 2:x + 3] = (255, 0, 0)
    assert classify(reference, variant, bounds).unexplained >= 20
    assert "undefined" not in envelopes(SCENES["refraction-grazing-cg"]()).bounds


def test_the_summary_line_names_what_failed():
    assert summary_line([], 12) == "12/12 scenes passed"
    assert summary_line(["a", "b", "c"], 12) == "FAILED: 3 of 12 scenes: a, b, c"
    assert summary_line([], 10, "bugs", "caught") == "10/10 bugs caught"


def test_the_twins_pass_every_scene_on_the_gl_device(capsys):
    require_gl()
    assert main(["check", "--twins", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["passed"] and len(result["scenes"]) == len(SCENES)
    assert result["summary"] == f"{len(SCENES)}/{len(SCENES)} scenes passed"
    for verdict in result["scenes"]:
        assert verdict["unexplained"] <= verdict["budget"], verdict


def test_the_references_as_images_pass_and_a_painted_one_fails_with_a_report(
        export, tmp_path, capsys):
    images = copy_images(export, tmp_path / "images")
    assert main(["check", "--bundle", str(export), "--images", str(images)]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "2/2 scenes passed"
    picture = iio.imread(images / f"{NAMES[1]}.png")
    picture[10:30, 20:60] = (0, 255, 0)
    iio.imwrite(images / f"{NAMES[1]}.png", picture)
    report = tmp_path / "report"
    assert main(["check", "--bundle", str(export), "--images", str(images), "--json",
                 "--out", str(report)]) == 1
    result = json.loads(capsys.readouterr().out)
    assert result["summary"] == f"FAILED: 1 of 2 scenes: {NAMES[1]}"
    failed = {v["scene"]: v for v in result["scenes"]}[NAMES[1]]
    assert failed["unexplained"] >= 700 and not failed["passed"]
    assert sorted(p.name for p in report.iterdir()) == sorted([
        "report.md", "report.html", f"{NAMES[1]}.heat.png", f"{NAMES[1]}.classes.png"])
    markdown = (report / "report.md").read_text()
    assert f"**FAILED: 1 of 2 scenes: {NAMES[1]}**" in markdown.splitlines()[2]
    heat = iio.imread(report / f"{NAMES[1]}.heat.png")
    painted = heat[10:30, 20:60].astype(int)                  # unexplained: magenta,
    assert (painted[..., 1] == 0).all() and (painted[..., 0] == painted[..., 2]).all()
    assert (painted[..., 0] >= 64).all()                      # at least a quarter bright


def test_a_missing_image_fails_the_scene_as_missing(export, tmp_path, capsys):
    images = copy_images(export, tmp_path / "images")
    (images / f"{NAMES[0]}.png").unlink()
    assert main(["check", "--bundle", str(export), "--images", str(images)]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert lines[-1] == f"FAILED: 1 of 2 scenes: {NAMES[0]} (missing)"


def test_an_image_of_the_wrong_size_exits_2_naming_the_scene(export, tmp_path, capsys,
                                                             no_rendering):
    images = copy_images(export, tmp_path / "images")
    iio.imwrite(images / f"{NAMES[1]}.png", np.zeros((96, 95, 3), np.uint8))
    refused(main, ["check", "--bundle", str(export), "--images", str(images)], capsys,
            NAMES[1], "expected 96x96 pixels, got 95x96")


def test_a_bundle_with_a_missing_file_exits_2_naming_scene_and_file(export, tmp_path,
                                                                    capsys, no_rendering):
    broken = tmp_path / "suite"
    shutil.copytree(export, broken)
    (broken / NAMES[0] / "meshes" / "sphere.npz").unlink()
    refused(main, ["check", "--bundle", str(broken), "--twins"], capsys,
            NAMES[0], "meshes/sphere.npz")


def test_glsl_that_does_not_compile_exits_2_with_the_compiler_s_line(tmp_path, capsys):
    require_gl()
    program = SCENES[NAMES[0]]().programs["reflect"].build().glsl
    vertex, fragment = tmp_path / "reflect.vert", tmp_path / "reflect.frag"
    vertex.write_text(program.vertex_source)
    fragment.write_text(program.fragment_source.replace("void main", "vec3 oops main"))
    line = refused(main, ["check", "--glsl", "reflect", str(vertex), str(fragment)], capsys,
                   NAMES[0], str(fragment), "error")
    assert str(vertex) not in line


def test_glsl_of_the_twins_passes_the_scenes_that_use_it(tmp_path, capsys):
    require_gl()
    program = SCENES[NAMES[1]]().programs["reflect"].build().glsl
    vertex, fragment = tmp_path / "reflect.vert", tmp_path / "reflect.frag"
    vertex.write_text(program.vertex_source)
    fragment.write_text(program.fragment_source)
    assert main(["check", "--scenes", NAMES[1], "--glsl", "reflect", str(vertex),
                 str(fragment)]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "1/1 scenes passed"


@pytest.mark.parametrize("argv, words", [
    (["check"], ["one of the arguments"]),
    (["check", "--twins", "--images", "x"], ["not allowed with"]),
    (["check", "--twins", "--scenes", "no-such-scene"], ["no-such-scene"]),
    (["check", "--images", "/no/such/folder"], ["/no/such/folder"]),
    (["check", "--twins", "--workers", "0"], ["--workers"]),
])
def test_bad_options_exit_2_in_one_line_before_any_work(argv, words, capsys, no_rendering):
    refused(main, argv, capsys, *words)


def test_export_refuses_a_file_and_leaves_no_partial_folder(tmp_path, capsys, monkeypatch):
    target = tmp_path / "file"
    target.write_text("")
    refused(main, ["export", str(target)], capsys, "is a file")
    from softpipe.oracle import __main__ as command

    def fail(scene, folder):
        raise RuntimeError("disk full")
    monkeypatch.setattr(command, "export_scene", fail)
    with pytest.raises(RuntimeError):
        main(["export", str(tmp_path / "new")])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_two_workers_give_the_verdicts_of_one(export, tmp_path, capsys):
    images = copy_images(export, tmp_path / "images")
    picture = iio.imread(images / f"{NAMES[0]}.png")
    picture[50:60, 40:45] = (0, 0, 255)
    iio.imwrite(images / f"{NAMES[0]}.png", picture)
    runs = []
    for workers in ("1", "2"):
        assert main(["check", "--bundle", str(export), "--images", str(images), "--json",
                     "--workers", workers]) == 1
        runs.append(json.loads(capsys.readouterr().out))
    assert runs[0] == runs[1] and runs[0]["scenes"][0]["unexplained"] == 50
