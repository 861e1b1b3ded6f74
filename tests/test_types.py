"""The type check: ``python -m mypy`` with pyproject.toml's [tool.mypy] finds no error
in softpipe/ and checks every module of it."""

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_mypy_finds_no_error_in_softpipe():
    if importlib.util.find_spec("mypy") is None:
        message = "mypy not installed (pip install -e '.[dev]')"
        if os.environ.get("CI"):
            pytest.fail(f"CI is set, so the type check must run: {message}")
        pytest.skip(message)
    result = subprocess.run([sys.executable, "-m", "mypy"], cwd=ROOT, capture_output=True,
                            text=True, timeout=600)
    output = result.stdout + result.stderr
    assert result.returncode == 0, f"mypy failed:\n{output}"
    checked = re.search(r"no issues found in (\d+) source files", output)
    modules = len(list((ROOT / "softpipe").rglob("*.py")))
    assert checked and int(checked.group(1)) == modules, (
        f"mypy should check all {modules} modules of softpipe/:\n{output}")
