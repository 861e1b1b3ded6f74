"""The lecture notebooks (examples/notebooks/) run top to bottom; a cell that raises fails.

They execute with nbclient and the python3 kernel of ipykernel (the ``dev`` extra).
Where those are missing the tests are skipped, unless the environment variable CI is
set: there they fail, so CI cannot pass without running the notebooks.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parent.parent / "examples" / "notebooks")
                   .glob("[0-9][0-9]_*.ipynb"))
NEEDED = ("nbclient", "nbformat", "ipykernel")


def _require() -> None:
    missing = []
    for name in NEEDED:
        try:
            importlib.import_module(name)
        except ImportError:
            missing.append(name)
    if missing:
        message = f"{', '.join(missing)} not installed (pip install -e '.[dev]')"
        if os.environ.get("CI"):
            pytest.fail(f"CI is set, so the notebooks must run: {message}")
        pytest.skip(message)


def test_all_five_chapters_have_a_notebook():
    assert [path.name[:2] for path in NOTEBOOKS] == ["01", "02", "03", "04", "05"]


def test_notebooks_are_committed_without_outputs():
    import json
    for path in NOTEBOOKS:
        cells = json.loads(path.read_text())["cells"]
        stale = [i for i, cell in enumerate(cells)
                 if cell.get("outputs") or cell.get("execution_count")]
        assert not stale, f"{path.name}: cells {stale} keep outputs (clear them)"


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda path: path.stem)
def test_notebook_runs(path):
    _require()
    import nbformat
    from nbclient import NotebookClient

    notebook = nbformat.read(path, as_version=4)
    NotebookClient(notebook, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(path.parent)}}).execute()
