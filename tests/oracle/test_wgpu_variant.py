"""The wgpu variant (examples/wgpu_variant): the WGSL reflection program on a second GPU
API renders the exported golden scenes as softpipe does.

Needs wgpu-py (the ``wgpu`` extra) and a Vulkan (or Metal, D3D12) adapter, e.g. Mesa's
lavapipe (mesa-vulkan-drivers); skipped without them, except in a CI job that installed
the wgpu extra (the main job; tests/conftest.py, ci_requires): there they fail.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ci_requires

VARIANT = Path(__file__).resolve().parents[2] / "examples" / "wgpu_variant"
sys.path.insert(0, str(VARIANT))
import render_bundles  # noqa: E402
import wgpu_reflection as wr  # noqa: E402


@pytest.fixture(scope="module")
def renderer() -> wr.ReflectionRenderer:
    """The variant's renderer; skips where wgpu or an adapter is missing, except in a CI
    job that installed the wgpu extra (tests/conftest.py, ci_requires): there it fails."""
    try:
        import wgpu  # noqa: F401
    except ImportError as error:
        if ci_requires("wgpu"):
            pytest.fail(f"CI installed the wgpu extra, so its tests must run: {error}")
        pytest.skip('wgpu-py not installed (pip install -e ".[wgpu]")')
    try:
        return wr.ReflectionRenderer()
    except wr.WgpuUnavailableError as error:
        if ci_requires("wgpu"):
            pytest.fail(f"CI is set, so the wgpu variant's tests must run: {error}")
        pytest.skip(f"no wgpu adapter here: {error}")


@pytest.fixture(scope="module")
def export(tmp_path_factory) -> Path:
    from softpipe.oracle.bundle import export_scene, write_manifest
    from softpipe.oracle.scenes import all_scenes

    folder = tmp_path_factory.mktemp("export")
    write_manifest(folder, [export_scene(scene, folder / scene.name) for scene in all_scenes()])
    return folder


# GL 4.6 table 8.19 inverted: face k's direction at (sc, tc) = (2s - 1, 2t - 1)
FACE_DIRECTIONS = [lambda sc, tc: (1.0, -tc, -sc), lambda sc, tc: (-1.0, -tc, sc),
                   lambda sc, tc: (sc, 1.0, tc), lambda sc, tc: (sc, -1.0, -tc),
                   lambda sc, tc: (sc, -tc, 1.0), lambda sc, tc: (-sc, -tc, -1.0)]


def _look_up(renderer, cube: wr.Texture, direction, per_fragment: bool) -> np.ndarray:
    """The environment's colour at ``direction``, through the program: a screen-filling
    quad whose modelToWorld takes every vertex to the origin and the normal (0, 0, 1) to
    one perpendicular to ``direction``, so R = I = -eyePositionW = direction; reflectivity
    1 (the decal drops out)."""
    d = np.asarray(direction, float)
    n = np.cross(d, [0.0, 1.0, 0.0] if abs(d[1]) < 0.9 else [1.0, 0.0, 0.0])
    to_world = np.zeros((4, 4))
    to_world[:3, 2], to_world[3, 3] = n, 1.0
    quad = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1], [-1, 1, 0, 1]], float)
    draw = wr.Draw(quad, np.tile([0.0, 0.0, 1.0], (4, 1)), np.zeros((4, 2)),
                   np.array([[0, 1, 2], [0, 2, 3]]), np.eye(4), to_world, -d, 1.0,
                   wr.Texture([np.zeros((1, 1, 4))]), cube, per_fragment=per_fragment)
    return renderer.render(4, 4, [draw])


@pytest.mark.parametrize("per_fragment", [False, True])
def test_each_face_reads_gl_texels(renderer, per_fragment):
    """Each face's texel centres (the face's centre among them) read that texel: faces in
    GL's order and orientation, (s, t) by GL's table, row 0 at t = 0, every texel of the
    3 x 3 faces a different colour, NEAREST."""
    size = 3
    faces = np.zeros((6, size, size, 4))
    faces[..., 0] = np.arange(6)[:, None, None] / 5.0
    faces[..., 1] = np.arange(size)[None, None, :] / (size - 1)     # column i: s
    faces[..., 2] = np.arange(size)[None, :, None] / (size - 1)     # row j: t
    faces[..., 3] = 1.0
    cube = wr.Texture([faces], wr.NEAREST, wr.NEAREST, wr.CLAMP_TO_EDGE, wr.CLAMP_TO_EDGE)
    for face, direction_of in enumerate(FACE_DIRECTIONS):
        for j in range(size):
            for i in range(size):
                s, t = (i + 0.5) / size, (j + 0.5) / size
                image = _look_up(renderer, cube, direction_of(2 * s - 1, 2 * t - 1),
                                 per_fragment)
                expected = np.rint(faces[face, j, i] * 255)
                assert (image == expected).all(), (face, i, j, image[0, 0], expected)


def test_exported_reflection_scenes_pass_the_check(renderer, export, tmp_path, capsys):
    """Every exported reflection scene, drawn by the variant from the bundle files alone,
    passes ``python -m softpipe.oracle check --images`` against the export's references;
    the per-pixel agreement prints with ``pytest -s``."""
    from softpipe.oracle.__main__ import main
    from softpipe.oracle.bundle import read_variant_image

    drawn, skipped = render_bundles.render_bundles(export, tmp_path, renderer)
    manifest = json.loads((export / "manifest.json").read_text())
    cube_reflection = set()
    for entry in manifest["scenes"]:
        specs = json.loads((export / entry["folder"] / "scene.json").read_text())["programs"]
        if specs and all(spec["factory"] == "reflection_program"
                         and spec["kwargs"].get("environment", "cube") == "cube"
                         for spec in specs.values()):
            cube_reflection.add(entry["name"])
    assert len(cube_reflection) >= 2
    assert set(drawn) <= cube_reflection and len(drawn) >= 2, skipped
    for name in drawn:
        entry = next(e for e in manifest["scenes"] if e["name"] == name)
        mine = read_variant_image(tmp_path / f"{name}.png", name, entry["width"],
                                  entry["height"]).astype(int)
        reference = read_variant_image(export / entry["folder"] / "reference.png", name,
                                       entry["width"], entry["height"]).astype(int)
        diff = np.abs(mine - reference).max(axis=2)
        with capsys.disabled():
            print(f"\n{name}: within 2/255 {100 * (diff <= 2).mean():.2f}%, "
                  f"max diff {diff.max()}")
    capsys.readouterr()
    status = main(["check", "--images", str(tmp_path), "--bundle", str(export),
                   "--scenes", *sorted(drawn), "--json"])
    verdicts = json.loads(capsys.readouterr().out)
    assert status == 0, verdicts["summary"]
    assert sorted(v["scene"] for v in verdicts["scenes"]) == sorted(drawn)


def test_other_programs_are_skipped_with_the_reason(renderer, export, tmp_path):
    """A scene whose program is not the reflection program with a cube map is not drawn,
    and the reason names the program."""
    name = "reflection-cube-per-vertex"
    copy = tmp_path / "export"
    shutil.copytree(export, copy)
    description = json.loads((copy / name / "scene.json").read_text())
    for spec in description["programs"].values():
        spec["kwargs"]["environment"] = "latlong"
    (copy / name / "scene.json").write_text(json.dumps(description))
    drawn, skipped = render_bundles.render_bundles(copy, tmp_path / "out", renderer)
    assert name not in drawn and "latlong" in skipped[name]
    assert not (tmp_path / "out" / f"{name}.png").exists()
