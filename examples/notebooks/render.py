"""Run the lecture notebooks and write their rendered pages: docs/notebooks/NAME.md with
the output images as PNG files in docs/notebooks/NAME/, so they can be read without
running them. Executes with nbclient and the python3 kernel (the ``dev`` extra); the
committed notebooks keep no outputs.

    python examples/notebooks/render.py                 # all five
    python examples/notebooks/render.py 03_planar_reflection.ipynb --out /tmp/pages
"""

from __future__ import annotations

import argparse
import base64
import shutil
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
NOTEBOOKS = sorted(HERE.glob("[0-9][0-9]_*.ipynb"))
DEFAULT_OUT = HERE.parent.parent / "docs" / "notebooks"
WIDGET = "application/vnd.jupyter.widget-view+json"


def execute(path: Path, timeout: int = 600):
    """The notebook at ``path`` run top to bottom in its folder; raises on a cell's error
    (nbclient's CellExecutionError). Returns the notebook and the seconds it took."""
    import nbformat
    from nbclient import NotebookClient

    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(notebook, timeout=timeout, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}})
    start = time.perf_counter()
    client.execute()
    return notebook, time.perf_counter() - start


def _fence(text: str, language: str = "") -> list[str]:
    return [f"```{language}", text.rstrip("\n"), "```", ""]


def markdown(notebook, name: str, images: Path) -> str:
    """The executed notebook as Markdown: markdown cells as they are, code in fences,
    text outputs in fences, PNG outputs written into ``images`` and linked."""
    lines: list[str] = []
    count = 0
    for index, cell in enumerate(notebook.cells):
        if cell.cell_type == "markdown":
            lines += [cell.source, ""]
            continue
        if cell.cell_type != "code" or not cell.source.strip():
            continue
        lines += _fence(cell.source, "python")
        stream = []
        for output in cell.get("outputs", []):
            if output.output_type == "stream":
                stream.append(output.text)
                continue
            if stream:
                lines += _fence("".join(stream))
                stream = []
            data = output.get("data", {})
            if output.output_type == "error":
                lines += _fence("\n".join(output.traceback))
            elif "image/png" in data:
                count += 1
                image = images / f"{index:02d}-{count}.png"
                image.write_bytes(base64.b64decode(data["image/png"]))
                lines += [f"![output of cell {index}]({name}/{image.name})", ""]
            elif "text/markdown" in data:
                lines += [data["text/markdown"], ""]
            elif WIDGET in data:
                lines += ["*(A slider here when the notebook runs with ipywidgets.)*", ""]
            elif "text/plain" in data:
                lines += _fence(data["text/plain"])
        if stream:
            lines += _fence("".join(stream))
    return "\n".join(lines)


def render(path: Path, out: Path) -> float:
    """Execute one notebook and write out/NAME.md and out/NAME/*.png; returns seconds."""
    notebook, seconds = execute(path)
    name = path.stem
    images = out / name
    shutil.rmtree(images, ignore_errors=True)
    images.mkdir(parents=True)
    header = (f"<!-- Rendered from examples/notebooks/{path.name} by "
              f"examples/notebooks/render.py; do not edit. -->\n\n"
              f"*The notebook [examples/notebooks/{path.name}]"
              f"(../../examples/notebooks/{path.name}), run top to bottom "
              f"({seconds:.0f} s on the machine that rendered it); the times in its "
              f"tables are that machine's.*\n\n")
    (out / f"{name}.md").write_text(header + markdown(notebook, name, images))
    return seconds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("notebooks", nargs="*", type=Path,
                        help="notebooks to render (default: all in this folder)")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT,
                        help="folder of the pages (default: docs/notebooks)")
    args = parser.parse_args(argv)
    paths = [p if p.is_absolute() or p.exists() else HERE / p for p in args.notebooks]
    args.out.mkdir(parents=True, exist_ok=True)
    for path in paths or NOTEBOOKS:
        seconds = render(path.resolve(), args.out)
        print(f"{path.name}: {seconds:.1f} s -> {args.out / (path.stem + '.md')}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
