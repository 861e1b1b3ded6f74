"""softpipe's compiled code is keyed on all of its sources: a change to a function in one
file reaches the cached functions of other files that call it (Numba's own cache key
sees only the defining file)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import softpipe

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


def test_numba_cache_dir_is_keyed_unless_the_user_sets_one(tmp_path):
    code = "import softpipe, numba; print(numba.config.CACHE_DIR)"
    environment = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    keyed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           check=True, env={**environment, "SOFTPIPE_CACHE_DIR": str(tmp_path)})
    from softpipe.compile_cache import SOURCES_HASH
    assert keyed.stdout.strip() == str(tmp_path / "numba" / SOURCES_HASH)
    chosen = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True, env={**environment, "NUMBA_CACHE_DIR": str(tmp_path)})
    assert chosen.stdout.strip() == str(tmp_path)
