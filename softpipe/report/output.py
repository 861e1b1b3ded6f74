"""Writing the report: a Markdown table per technique, one CSV and one JSON of all rows,
an error-against-time plot per technique (matplotlib, optional) and reference images,
each file written whole (:func:`softpipe.cli.replaced_at_end`)."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from ..cli import replaced_at_end

COLUMNS = ("technique", "variant", "median_ms", "min_ms", "max_ms", "spread", "compile_s",
           "rmse", "psnr", "max_error", "share_off", "iou", "pareto", "note")


def _number(value, digits: int) -> str:
    if value is None:
        return "-"
    if isinstance(value, float) and math.isinf(value):
        return "inf"
    return f"{value:.{digits}f}"


def markdown_table(technique: dict) -> str:
    """One technique's section: title, scene, reference (and its check), the table."""
    header, rows = table_cells(technique)
    lines = [f"## {technique['title']} (`{technique['name']}`, lecture {technique['lecture']})"]
    for note in table_notes(technique):
        lines += ["", note]
    lines += ["", "| " + " | ".join(header) + " |",
              "|" + "|".join(["---"] + ["---:"] * (len(header) - 3) + [":---:", "---"]) + "|"]
    lines += ["| " + " | ".join(cells) + " |" for cells in rows]
    if technique.get("plot"):
        lines += ["", f"![{technique['name']}: error against time]({technique['plot']})"]
    return "\n".join(lines) + "\n"


def table_notes(technique: dict) -> list[str]:
    """The sentences above a technique's table: its scene, reference and reference check."""
    notes = [f"Scene: {technique['scene']}.",
             f"Reference ({technique['reference_kind']}): {technique['reference']} "
             f"(scene and reference built in {technique['setup_s']:.1f} s)."]
    check = technique.get("check")
    if check:
        text = (f"Reference check ({check['method']}): RMSE {check['rmse']:.4f}, max "
                f"{check['max_error']:.3f} (stated bound: RMSE <= {check['bound_rmse']})")
        if "float32_rmse" in check:
            text += f"; the geometry in float32 instead: RMSE {check['float32_rmse']:.1e}"
        notes.append(text + ".")
    return notes


def table_cells(technique: dict) -> tuple[list[str], list[list[str]]]:
    """A technique's table as text: the header and a row of cells per variant (the IoU
    column only where a variant has one)."""
    rows = technique["rows"]
    iou = any(row.get("iou") is not None for row in rows)
    header = ["variant", "ms / frame", "min - max", "compile s", "RMSE", "PSNR dB",
              "max err", "> 1/255"] + (["IoU"] if iou else []) + ["Pareto", "note"]
    table = []
    for row in rows:
        cells = [row["variant"], _number(row["median_ms"], 2),
                 f"{row['min_ms']:.2f} - {row['max_ms']:.2f}", _number(row["compile_s"], 2),
                 _number(row["rmse"], 4), _number(row["psnr"], 1), _number(row["max_error"], 3),
                 f"{100 * row['share_off']:.1f}%"]
        if iou:
            cells.append(_number(row.get("iou"), 3))
        cells += ["yes" if row["pareto"] else "", row.get("note", "")]
        table.append(cells)
    return header, table


def write_csv(path: Path, techniques: list[dict]) -> None:
    with replaced_at_end(path) as temporary, open(temporary, "w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for technique in techniques:
            for row in technique["rows"]:
                writer.writerow({**row, "technique": technique["name"]})


def _finite(value):
    """JSON has no infinity: an infinite PSNR (identical images) is written as null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return value


def write_json(path: Path, report: dict) -> None:
    write_text(path, json.dumps(_finite(report), indent=2) + "\n")


def write_text(path: Path, text: str) -> None:
    with replaced_at_end(path) as temporary:
        temporary.write_text(text)


def plot_available() -> bool:
    """Whether matplotlib can be imported (the optional extra ``plot``)."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def write_plot(path: Path, technique: dict) -> None:
    """RMSE (log) against median ms per frame, one labelled point per variant, the
    Pareto front joined by a line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = technique["rows"]
    times = np.array([row["median_ms"] for row in rows])
    errors = np.maximum([row["rmse"] for row in rows], 1e-6)
    front = np.array([row["pareto"] for row in rows])
    figure, axes = plt.subplots(figsize=(8.0, 5.0), dpi=100)
    axes.scatter(times[~front], errors[~front], color="tab:gray", label="dominated")
    axes.scatter(times[front], errors[front], color="tab:red", label="Pareto front")
    order = np.argsort(times[front])
    axes.plot(times[front][order], errors[front][order], color="tab:red", linewidth=1)
    for k, (t, e, row) in enumerate(zip(times, errors, rows, strict=True)):
        axes.annotate(row["variant"], (t, e), textcoords="offset points",
                      xytext=(5, 6 if k % 2 == 0 else -11), fontsize=7)
    axes.margins(x=0.35, y=0.15)
    axes.set_yscale("log")
    axes.set_xlabel("median ms per frame")
    axes.set_ylabel("RMSE against the reference")
    axes.set_title(technique["title"], fontsize=10)
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    with replaced_at_end(path) as temporary:
        figure.savefig(temporary)
    plt.close(figure)


def write_image(path: Path, image: np.ndarray) -> None:
    """An (H, W, C) float image, top row first, as an RGB PNG."""
    import imageio.v3 as iio
    pixels = np.rint(np.clip(image[..., :3], 0.0, 1.0) * 255).astype(np.uint8)
    with replaced_at_end(path) as temporary:
        iio.imwrite(temporary, pixels)
