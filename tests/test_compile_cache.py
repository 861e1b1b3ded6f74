"""softpipe's compiled code is keyed on all of its sources: a change to a function in one
file reaches the cached functions of other files that call it (Numba's own cache key
sees only the defining file)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import softpipe

pytestmark = pytest.mark.slow       # fresh Python processes, the first compiling from scratch

CALL = ("from softpipe.textures.sampling import unit_direction; "
        "print([round(v, 9) for v in unit_direction(3.0, 0.0, 4.0)])")


def run(package_root: Path, cache: Path, **env) -> str:
    environment = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    environment.update(PYTHONPATH=str(package_root), SOFTPIPE_CACHE_DIR=str(cache), **env)
    result = subprocess.run([sys.executable, "-c", CALL], env=environment, cwd=package_root,
                            capture_output=True, text=True, timeout=600, check=True)
    return result.stdout.strip()


def test_a_changed_callee_in_another_file_is_not_served_stale(tmp_path):
    """unit_direction (textures/sampling.py) calls cg.normalize (softpipe/cg.py): after
    normalize changes, a second process must run the new normalize, not load the
    machine code compiled against the old one."""
    copy = tmp_path / "tree"
    shutil.copytree(Path(softpipe.__file__).parent, copy / "softpipe",
                    ignore=shutil.ignore_patterns("__pycache__", "examples"))
    cache = tmp_path / "cache"
    assert run(copy, cache) == "[0.6, 0.0, 0.8]"
    cg = copy / "softpipe" / "cg.py"
    cg.write_text(cg.read_text().replace("return (x * inv, y * inv, z * inv)",
                                         "return (x * inv, y * inv, -z * inv)"))
    assert run(copy, cache) == "[0.6, 0.0, -0.8]"


USER_MODULE = """
from numba import njit

@njit(cache=True)
def twice(x):
    return 2.0 * x
"""


def test_only_softpipe_s_functions_go_to_its_keyed_cache(tmp_path):
    """Importing softpipe leaves Numba's configuration as it was; softpipe's cached
    functions land under keyed_dir(), a user's cached function where Numba puts it (the
    __pycache__ beside its file), not in softpipe's folder."""
    (tmp_path / "user_code.py").write_text(USER_MODULE)
    code = ("import numba; before = numba.config.CACHE_DIR; import softpipe, user_code; "
            "from softpipe.textures.sampling import unit_direction; "
            "user_code.twice(1.0); unit_direction(3.0, 0.0, 4.0); "
            "print(repr(before), repr(numba.config.CACHE_DIR))")
    environment = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    cache = tmp_path / "softpipe-cache"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True, cwd=tmp_path,
                            env={**environment, "SOFTPIPE_CACHE_DIR": str(cache),
                                 "PYTHONPATH": str(tmp_path)})
    before, after = result.stdout.split()
    assert before == after == "''"
    from softpipe.compile_cache import SOURCES_HASH
    keyed = cache / "numba" / SOURCES_HASH
    assert any(path.name.startswith("sampling.unit_direction") for path in keyed.rglob("*.nbi"))
    assert not any("user_code" in path.name for path in cache.rglob("*"))
    assert any(path.name.startswith("user_code.twice")
               for path in (tmp_path / "__pycache__").glob("*.nbi"))


DRAW_EVERY_DEMO = """
import softpipe as sp
from softpipe.demo import DEMOS, Frame
for entry in DEMOS.values():
    entry.draw(sp.Context(48, 32), Frame())
"""


def cache_listing(cache: Path) -> dict[str, int]:
    return {str(path.relative_to(cache)): path.stat().st_size
            for path in cache.rglob("*") if path.is_file()}


def test_drawing_every_demo_again_leaves_the_cache_as_it_was(tmp_path):
    """Warm means warm: once a process has drawn every demo, later processes load all of
    it (loops, samplers, the vertex programs' per-vertex kernels) and write nothing: a
    function whose cache misses would add a new .nbc file in each of them."""
    environment = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    environment["SOFTPIPE_CACHE_DIR"] = str(tmp_path)
    listings = []
    for _ in range(3):
        subprocess.run([sys.executable, "-c", DRAW_EVERY_DEMO], env=environment, check=True,
                       capture_output=True, text=True, timeout=1200)
        listings.append(cache_listing(tmp_path))
    assert listings[0], "nothing was cached"
    assert listings[1] == listings[0]
    assert listings[2] == listings[0]


def test_importing_softpipe_and_the_demos_loads_neither_trimesh_nor_imageio():
    """Start-up stays short: trimesh (0.1 s) and imageio (40 ms) are imported where a mesh
    is built or loaded and where an image is read or written."""
    code = ("import sys, softpipe, softpipe.demo, softpipe.bench; "
            "print(sorted(m for m in ('trimesh', 'imageio') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


def test_the_uncompiled_subpackages_hold_no_numba_code():
    """SOURCES_HASH leaves out UNCOMPILED: true only while none of their modules compiles
    anything (no numba import, no njit, no fragment program of their own)."""
    from softpipe.compile_cache import _PACKAGE, UNCOMPILED
    for package in UNCOMPILED:
        for path in sorted((_PACKAGE / package).rglob("*.py")):
            text = path.read_text()
            for word in ("numba", "njit", "@fragment_program"):
                assert word not in text, f"{path}: mentions {word}: remove it from UNCOMPILED"
