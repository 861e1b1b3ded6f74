"""One technique of ``python -m softpipe.report``, run small in a notebook and shown as its
error-against-time table.

    from softpipe.report.notebook import show_report
    show_report("planar-mirror")          # the report's table for one technique, at 64 x 64
"""

from __future__ import annotations

from ..cli import Progress
from ..teaching.display import in_kernel
from .runner import run_technique
from .table import TechniqueTable
from .techniques import TECHNIQUES


def show_report(technique: str, size: tuple[int, int] = (64, 64),
                repeat: int = 5) -> TechniqueTable:
    """Run one technique of ``python -m softpipe.report`` at a small ``size`` and show its
    error-against-time table in the notebook (nothing outside a Jupyter kernel); returns
    the result, a :class:`~softpipe.report.table.TechniqueTable` (a dict, its ``rows`` as
    plain data, printing as the Markdown table). The times are this machine's, now;
    docs/report.md has the 256 x 256 run."""
    if technique not in TECHNIQUES:
        raise ValueError(f"technique: expected one of {', '.join(TECHNIQUES)}, got "
                         f"{technique!r}")
    result = run_technique(TECHNIQUES[technique], size, repeat, Progress(1, quiet=True))
    result.pop("_reference_image")
    table = TechniqueTable(result)
    if in_kernel():
        from IPython.display import display
        display(table)
    return table
