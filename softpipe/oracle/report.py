"""The check's report: a summary line, then per scene the differing pixels, their
classes, the unexplained pixels against the budget and the largest difference; a diff
heat map for each failing scene and a class map for each scene that differs, as PNG
files beside ``report.md`` and a self-contained ``report.html``."""

from __future__ import annotations

import html
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from softpipe.textures.preview import png_bytes

from .check import CheckResult
from .classify import CLASSES, Verdict

CLASS_COLOURS = np.array([
    (0, 0, 0),            # same
    (60, 120, 255),       # coverage
    (0, 200, 200),        # silhouette
    (80, 200, 60),        # lookup-tie
    (230, 200, 0),        # tir
    (240, 130, 0),        # mip-level
    (150, 150, 150),      # undefined
    (255, 0, 255),        # unexplained
], dtype=np.uint8)
"""A class map's colour for 0 (same) and each class of
:data:`~softpipe.oracle.classify.CLASSES`, in order."""

UNEXPLAINED = CLASS_COLOURS[-1]


def summary_line(failing: Sequence[str], total: int, noun: str = "scenes",
                 verb: str = "passed") -> str:
    """``"12/12 scenes passed"`` when nothing is ``failing``, else ``"FAILED: 3 of 12
    scenes: a, b, c"`` (``noun`` and ``verb`` name other things: ``"bugs"``,
    ``"caught"``)."""
    if not failing:
        return f"{total}/{total} {noun} {verb}"
    return f"FAILED: {len(failing)} of {total} {noun}: {', '.join(failing)}"


def check_summary(verdicts: Sequence[Verdict]) -> str:
    """The check's summary line; a scene without a variant image reads ``name
    (missing)``."""
    return summary_line([v.scene + (" (missing)" if v.missing else "")
                         for v in verdicts if not v.passed], len(verdicts))


def scene_line(verdict: Verdict) -> str:
    """One scene's verdict in a line."""
    if verdict.missing is not None:
        return f"MISSING {verdict.scene}: {verdict.missing}"
    classes = ", ".join(f"{name} {count}" for name, count in verdict.counts.items()
                        if count and name != "unexplained")
    return (f"{'PASS' if verdict.passed else 'FAIL'} {verdict.scene}: "
            f"{verdict.differing} pixels differ{f' ({classes})' if classes else ''}, "
            f"unexplained {verdict.unexplained}/{verdict.budget} allowed, "
            f"max diff {verdict.max_diff}/255")


def heat_map(reference: np.ndarray, variant: np.ndarray, verdict: Verdict) -> np.ndarray:
    """(H, W, 3) uint8: the largest channel difference between variant and reference,
    scaled so that ``max_diff`` is full brightness: grey where the pixel is explained
    (or within the tolerance), magenta where it is unexplained (dark magenta: a small
    difference), so the picture shows both where and how much."""
    difference = np.abs(variant.astype(np.int16) - reference).max(axis=2)
    level = difference / max(verdict.max_diff, 1)
    assert verdict.class_map is not None
    unexplained = verdict.class_map == len(CLASSES)
    tint = np.where(unexplained[..., None], UNEXPLAINED / 255.0, 1.0)
    brightness = np.where(unexplained, 0.25 + 0.75 * level, level)
    return np.rint(255 * brightness[..., None] * tint).astype(np.uint8)


def class_picture(verdict: Verdict) -> np.ndarray:
    """The class map in :data:`CLASS_COLOURS`."""
    assert verdict.class_map is not None
    return CLASS_COLOURS[verdict.class_map]


def write_report(folder: Path, results: Sequence[CheckResult], source: str) -> None:
    """``report.md``, ``report.html`` and the pictures in ``folder`` (which exists);
    ``source`` says what was checked."""
    verdicts = [result.verdict for result in results]
    pictures: dict[str, list[tuple[str, str]]] = {}
    for result in results:
        verdict, shown = result.verdict, []
        if verdict.class_map is not None and verdict.differing:
            assert result.reference is not None and result.variant is not None
            if not verdict.passed:
                name = f"{verdict.scene}.heat.png"
                (folder / name).write_bytes(png_bytes(heat_map(result.reference,
                                                               result.variant, verdict)))
                shown.append(("diff heat map (magenta: unexplained)", name))
            name = f"{verdict.scene}.classes.png"
            (folder / name).write_bytes(png_bytes(class_picture(verdict)))
            shown.append(("pixel classes", name))
        pictures[verdict.scene] = shown
    summary = check_summary(verdicts)
    (folder / "report.md").write_text(_markdown(verdicts, pictures, summary, source))
    (folder / "report.html").write_text(_html(verdicts, pictures, summary, source))


def _legend() -> list[tuple[str, str]]:
    return [(name, "#" + bytes(CLASS_COLOURS[index + 1]).hex())
            for index, name in enumerate(CLASSES)]


def _markdown(verdicts, pictures, summary: str, source: str) -> str:
    lines = [f"# softpipe.oracle check\n\n**{summary}**\n\nVariant: {source}. Class colours: "
             + ", ".join(f"{name} `{colour}`" for name, colour in _legend()) + "\n",
             "| scene | verdict | differing | " + " | ".join(CLASSES[:-1])
             + " | unexplained / budget | max diff |",
             "|---" * (len(CLASSES) + 4) + "|"]
    for v in verdicts:
        state = "missing" if v.missing else "pass" if v.passed else "**FAIL**"
        counts = " | ".join(str(v.counts.get(name, "")) for name in CLASSES[:-1])
        lines.append(f"| {v.scene} | {state} | {v.differing} | {counts} | "
                     f"{v.unexplained} / {v.budget} | {v.max_diff} |")
    for v in verdicts:
        lines.append(f"\n## {v.scene}\n\n{scene_line(v)}")
        lines += [f"\n{label}:\n\n![{v.scene} {label}]({name})"
                  for label, name in pictures[v.scene]]
    return "\n".join(lines) + "\n"


def _html(verdicts, pictures, summary: str, source: str) -> str:
    e = html.escape
    legend = " ".join(f'<span style="background:{colour};padding:0 6px">&nbsp;</span> '
                      f"{e(name)}" for name, colour in _legend())
    head = "".join(f"<th>{e(name)}</th>" for name in
                   ("scene", "verdict", "differing", *CLASSES[:-1], "unexplained / budget",
                    "max diff"))
    rows = []
    for v in verdicts:
        state = "missing" if v.missing else "pass" if v.passed else "FAIL"
        cells = [v.scene, state, v.differing, *(v.counts.get(n, "") for n in CLASSES[:-1]),
                 f"{v.unexplained} / {v.budget}", v.max_diff]
        style = "" if v.passed else ' class="fail"'
        rows.append(f"<tr{style}>" + "".join(f"<td>{e(str(c))}</td>" for c in cells)
                    + "</tr>")
    sections = []
    for v in verdicts:
        images = "".join(f'<figure><img src="{e(name)}" alt="{e(label)}" width="{3 * v.width}">'
                         f"<figcaption>{e(label)}</figcaption></figure>"
                         for label, name in pictures[v.scene])
        sections.append(f"<h2>{e(v.scene)}</h2><p>{e(scene_line(v))}</p>{images}")
    return ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\">"
            "<title>softpipe.oracle check</title><style>"
            "body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
            "td,th{border:1px solid #999;padding:2px 8px}tr.fail{background:#fdd}"
            "img{image-rendering:pixelated}figure{display:inline-block;margin:0 1em 1em 0}"
            f"</style></head><body><h1>softpipe.oracle check</h1><p><b>{e(summary)}</b></p>"
            f"<p>Variant: {e(source)}. Classes: {legend}</p>"
            f"<table><tr>{head}</tr>{''.join(rows)}</table>{''.join(sections)}"
            "</body></html>\n")
