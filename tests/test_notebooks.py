"""The lecture notebooks (examples/notebooks/): one per chapter, committed without outputs.

They are run top to bottom by building the documentation site (myst-nb executes each
one, and a cell that raises fails the build): tests/test_docs_site.py.
"""

from __future__ import annotations

import json
from pathlib import Path

NOTEBOOKS = sorted((Path(__file__).resolve().parent.parent / "examples" / "notebooks")
                   .glob("[0-9][0-9]_*.ipynb"))


def test_all_five_chapters_have_a_notebook():
    assert [path.name[:2] for path in NOTEBOOKS] == ["01", "02", "03", "04", "05"]


def test_notebooks_are_committed_without_outputs():
    for path in NOTEBOOKS:
        cells = json.loads(path.read_text())["cells"]
        stale = [i for i, cell in enumerate(cells)
                 if cell.get("outputs") or cell.get("execution_count")]
        assert not stale, f"{path.name}: cells {stale} keep outputs (clear them)"


def test_the_docs_site_renders_every_notebook():
    """docs/examples/notebooks is a link to examples/notebooks in the repository, and a
    copy of it in the sdist (which stores links as the files they point to)."""
    site_notebooks = Path(__file__).resolve().parent.parent / "docs" / "examples" / "notebooks"
    assert [(path.name, path.read_bytes()) for path in sorted(site_notebooks.glob("*.ipynb"))] \
        == [(path.name, path.read_bytes()) for path in NOTEBOOKS]
