"""Issue 15: an export replayed by an independent reader (tests/oracle/reader.py, which
imports nothing of softpipe.oracle) reproduces softpipe's reference images bit for bit,
for every scene of the suite."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import numpy as np
import pytest

from softpipe.oracle.bundle import export_scene, write_manifest
from softpipe.oracle.scenes import SCENES

from . import reader

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def export(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("export")
    write_manifest(folder, [export_scene(make(), folder / name) for name, make in SCENES.items()])
    return folder


def test_the_reader_imports_nothing_of_the_suite():
    tree = ast.parse(Path(reader.__file__).read_text())
    imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import)
                for alias in node.names}
    imported |= {node.module for node in ast.walk(tree)
                 if isinstance(node, ast.ImportFrom) and node.module}
    assert not any(name.startswith("softpipe.oracle") for name in imported), imported


@pytest.mark.parametrize("name", list(SCENES))
def test_the_reader_reproduces_the_reference_bit_for_bit(export: Path, name: str):
    folder = export / name
    reference = np.load(folder / "reference.npy")
    drawn = reader.draw_bundle(folder)
    assert drawn.dtype == reference.dtype == np.float32
    assert np.array_equal(drawn, reference), (
        f"{name}: {(drawn != reference).any(axis=-1).sum()} pixels differ")


def test_the_manifest_lists_every_scene_with_its_hash(export: Path):
    import hashlib
    manifest = json.loads((export / "manifest.json").read_text())
    assert [entry["name"] for entry in manifest["scenes"]] == list(SCENES)
    for entry in manifest["scenes"]:
        text = (export / entry["folder"] / "scene.json").read_bytes()
        assert hashlib.sha256(text).hexdigest() == entry["sha256"]


def test_the_exported_mip_levels_are_the_box_filter_of_level_0(export: Path):
    """Another API uploads the exported levels as they are; each must be the 2x2 mean of
    the level above (softpipe's chain, textures/texture.py), computed here again."""
    for entry in json.loads((export / "manifest.json").read_text())["scenes"]:
        scene = json.loads((export / entry["folder"] / "scene.json").read_text())
        for texture in scene["textures"].values():
            levels = reader.arrays(export / entry["folder"] / texture["file"])
            for k in range(1, texture["levels"]):
                above, level = levels[f"level{k - 1}"], levels[f"level{k}"]
                axis = 1 if texture["kind"] == "cube" else 0
                h, w = level.shape[axis:axis + 2]
                for side in (axis, axis + 1):        # a one-texel side repeats its texel
                    if above.shape[side] == 1:
                        above = np.repeat(above, 2, side)
                block = above.take(range(2 * h), axis).take(range(2 * w), axis + 1)
                shape = (*block.shape[:axis], h, 2, w, 2, 4)
                expected = block.reshape(shape).mean(axis=(axis + 1, axis + 3))
                np.testing.assert_allclose(level, expected, rtol=0, atol=1e-6)
