"""Every Python block of the README and of docs/*.md runs as written, pasted into a fresh
interpreter namespace in an empty folder (a block that needs the GL device is skipped
where there is none, and fails under CI as the GL tests do; so does one that needs dask)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tests.conftest import require_dask, require_gl

ROOT = Path(__file__).parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCKS = [(page, i, code) for page in PAGES
          for i, code in enumerate(re.findall(r"```python\n(.*?)```", page.read_text(), re.S))]


def test_the_docs_have_python_blocks():
    assert len(BLOCKS) >= 9


@pytest.mark.slow
@pytest.mark.parametrize("page, index, code", BLOCKS,
                         ids=[f"{page.relative_to(ROOT)}[{i}]" for page, i, _ in BLOCKS])
def test_each_python_block_runs_as_written(page, index, code, tmp_path, monkeypatch):
    if "softpipe.gl" in code:
        require_gl()
    if "dask" in code:
        require_dask()
    monkeypatch.chdir(tmp_path)
    exec(compile(code, f"{page.name} block {index}", "exec"), {"__name__": "__docs__"})
