"""What a notebook gets back from the report (show_report): a TechniqueTable, the result
dict, printing as its Markdown section and shown as an HTML table; displayed inside a
Jupyter kernel only."""

import types

import pytest

from softpipe.report import notebook
from softpipe.report.output import markdown_table
from softpipe.report.table import TechniqueTable


def result() -> dict:
    row = {"variant": "cube <32>", "median_ms": 1.5, "min_ms": 1.25, "max_ms": 2.0,
           "spread": 0.1, "compile_s": 0.5, "runs": 5, "rmse": 0.01234, "psnr": 38.2,
           "max_error": 0.25, "share_off": 0.125, "iou": None, "pareto": True, "note": "a & b"}
    return {"name": "planar-mirror", "title": "Planar mirror", "lecture": "3",
            "scene": "a floor", "reference": "ray traced", "reference_kind": "float64",
            "frames": 1, "setup_s": 0.4, "check": None,
            "rows": [row, {**row, "variant": "slow", "median_ms": 3.0, "pareto": False}],
            "_reference_image": None}


def test_a_table_prints_as_the_markdown_section_and_shows_as_html():
    data = result()
    table = TechniqueTable(data)
    assert table == data and table["rows"][0]["rmse"] == 0.01234     # still the plain dict
    assert str(table) == markdown_table(data)
    html = table._repr_html_()
    assert html.count("<tr>") == 3 and "<th>RMSE</th>" in html
    assert "<td>cube &lt;32&gt;</td>" in html and "<td>a &amp; b</td>" in html
    assert "<td>0.0123</td>" in html and "<td>12.5%</td>" in html and "<td>yes</td>" in html
    assert "<p>Scene: a floor.</p>" in html and "<code>planar-mirror</code>" in html


@pytest.mark.parametrize("in_kernel", [True, False])
def test_show_report_returns_the_table_and_displays_it_in_a_kernel_only(monkeypatch,
                                                                      in_kernel):
    IPython = pytest.importorskip("IPython")
    shown = []
    monkeypatch.setattr(notebook, "run_technique", lambda *args: result())
    monkeypatch.setattr(IPython, "get_ipython",
                        lambda: types.SimpleNamespace(kernel=object()) if in_kernel else None)
    monkeypatch.setattr(IPython.display, "display", shown.append)
    table = notebook.show_report("planar-mirror")
    assert isinstance(table, TechniqueTable) and "_reference_image" not in table
    assert shown == ([table] if in_kernel else [])
