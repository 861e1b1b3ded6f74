"""The seeded-bug catalogue (softpipe.oracle.bugs): every bug fails at least one golden
scene with unexplained pixels, and softpipe's own GLSL twins pass the same scenes.

The variants draw on the GL device: skipped without moderngl/EGL, failed under CI.
"""

from __future__ import annotations

import numpy as np
import pytest

from softpipe.oracle import bugs
from softpipe.oracle.scenes import all_scenes
from softpipe.programs import (
    DECAL,
    bump_program,
    dispersion_program,
    reflection_program,
    refraction_program,
)
from tests.conftest import require_gl

NAMES = [bug.name for bug in bugs.BUGS]


@pytest.fixture(scope="module")
def results() -> dict[str, bugs.BugResult]:
    require_gl()
    return {result.bug: result for result in bugs.run_bugs()}


@pytest.fixture(scope="module")
def twin_verdicts() -> dict:
    """Each scene drawn on the GL device with every program's unmutated twin."""
    require_gl()
    from softpipe.gl import GLDevice
    from softpipe.oracle.classify import classify, envelopes
    from softpipe.oracle.replay import render

    return {scene.name: classify(render(scene).rgb8,
                                 render(scene, device=GLDevice,
                                        programs=bugs.glsl_twins(scene)).rgb8,
                                 envelopes(scene))
            for scene in all_scenes()}


@pytest.mark.parametrize("name", NAMES)
def test_bug_fails_a_scene_with_unexplained_pixels(name, results):
    result = results[name]
    assert result.scenes, f"{name} applies to no golden scene"
    assert result.caught, f"{name} passes every scene it applies to: " + ", ".join(
        f"{v.scene} {v.counts}" for v in result.scenes)
    worst = result.worst
    assert worst is not None and worst.unexplained > worst.budget


@pytest.mark.parametrize("name", NAMES)
def test_unmutated_twins_pass_the_same_scenes(name, results, twin_verdicts):
    for verdict in results[name].scenes:
        twin = twin_verdicts[verdict.scene]
        assert twin.passed, f"{verdict.scene}: the twins fail ({twin.counts})"


def test_every_bug_names_itself_in_the_summary_line(results):
    line = bugs.summary_line(list(results.values()))
    assert line.startswith(f"caught {sum(r.caught for r in results.values())} of "
                           f"{len(NAMES)} seeded bugs")
    assert all(name in line for name in NAMES)


# -- the mutations themselves (no GL) ---------------------------------------------------

TWINS = [reflection_program(), reflection_program(per_fragment=True), refraction_program(),
         refraction_program("slide"), dispersion_program(), dispersion_program("exact"),
         dispersion_program(per_fragment=True), DECAL, bump_program("exact"),
         bump_program("cube", specular=True)]


@pytest.mark.parametrize("bug", [b for b in bugs.BUGS if b.edits], ids=lambda b: b.name)
def test_every_edit_of_a_bug_changes_some_lecture_twin(bug):
    for edit in bug.edits:
        edited = [edit.apply(stage, getattr(program.glsl, f"{stage}_source"))
                  != getattr(program.glsl, f"{stage}_source")
                  for program in TWINS for stage in bugs.STAGES]
        assert any(edited), f"{bug.name}: {edit.old!r} is in no twin"


def test_an_edit_of_the_library_applies_only_where_the_shader_calls_it():
    reflect_sign = next(b for b in bugs.BUGS if b.name == "reflect-sign")
    assert reflect_sign.mutated_shaders(refraction_program().glsl) is None   # no reflect
    assert reflect_sign.mutated_shaders(reflection_program().glsl) is not None


def test_the_shadow_matrix_transform_transposes_only_a_projective_modelview_matrix():
    from softpipe.oracle.scene import Scene
    from softpipe.oracle.scenes import common
    shadow = np.array([[1.0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 1, 0], [0, -1 / 3, 0, 1]])
    translate = np.eye(4)
    translate[0, 3] = 2.0
    calls = [("matrix_mode", "PROJECTION"), ("load_matrix", shadow.tolist()),
             ("matrix_mode", "MODELVIEW"), ("mult_matrix", translate.tolist()),
             ("mult_matrix", shadow.T.ravel().tolist()),         # 16 floats, column-major
             ("draw", {"mesh": "sphere", "program": None})]
    scene = Scene("s", "d", (), 8, 8, calls, meshes={"sphere": common.icosphere()})
    mutated = bugs.BUGS[NAMES.index("shadow-matrix-transposed")].transform(scene)
    assert mutated.calls[:4] == scene.calls[:4]
    assert np.array_equal(mutated.calls[4][1], shadow.T)
    no_shadow = Scene("t", "d", (), 8, 8, calls[:4] + calls[5:], meshes=scene.meshes)
    assert bugs.BUGS[NAMES.index("shadow-matrix-transposed")].transform(no_shadow) is None


def test_the_stencil_transform_writes_on_stencil_fail_instead():
    from softpipe.oracle.scene import Scene
    from softpipe.oracle.scenes import common
    calls = [("stencil_op", "KEEP", "KEEP", "KEEP"), ("stencil_op", "KEEP", "KEEP", "ZERO"),
             ("draw", {"mesh": "sphere", "program": None})]
    scene = Scene("s", "d", (), 8, 8, calls, meshes={"sphere": common.icosphere()})
    mutated = bugs.BUGS[NAMES.index("stencil-op-wrong")].transform(scene)
    assert mutated.calls[:2] == (("stencil_op", "KEEP", "KEEP", "KEEP"),
                                 ("stencil_op", "ZERO", "KEEP", "KEEP"))


# -- the command ------------------------------------------------------------------------

def test_bugs_command_prints_json_and_exits_0_when_its_bugs_are_caught(capsys, tmp_path):
    import json

    from softpipe.oracle.__main__ import main
    require_gl()
    assert main(["bugs", "--json", "--bugs", "srgb-linear", "--out", str(tmp_path)]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["summary"].startswith("caught 1 of 1 seeded bugs (100%): srgb-linear")
    assert (tmp_path / "bugs.md").read_text().startswith("caught 1 of 1")
    assert len(list(tmp_path.glob("srgb-linear.*.png"))) == 2


def test_bugs_command_refuses_an_out_that_is_a_file(capsys, tmp_path):
    from softpipe.oracle.__main__ import main
    from tests.conftest import refused
    (tmp_path / "file").write_text("")
    refused(main, ["bugs", "--out", str(tmp_path / "file")], capsys, "--out", "is a file")
