"""One technique of the report: build its scene and reference, then time and score each
variant (docs/report.md, "What a row says")."""

from __future__ import annotations

import math
import time

from .measure import measure
from .metrics import image_errors, iou, pareto_front, psnr

REFERENCE_KIND = "independent, float64 NumPy"


def run_technique(technique, size: tuple[int, int], repeat: int, progress=None,
                  index: int = 0) -> dict:
    """Build the technique's scene and reference, time and score every variant;
    ``progress`` (none by default, as in a worker process) shows each variant at
    ``index``, the technique's place in the run. The result is plain data (its reference
    image a NumPy array), which pickles back from a worker."""
    if progress is not None:
        progress.show(index, f"{technique.name}: reference")
    start = time.perf_counter()
    setup = technique.make(size)
    setup_s = time.perf_counter() - start
    rows = []
    for k, variant in enumerate(setup.variants):
        if progress is not None:
            progress.show(index + k / len(setup.variants), f"{technique.name}: {variant.name}")
        timing, images = measure(variant.run, repeat, frames=technique.frames)
        scores = [image_errors(image, reference, setup.mask)
                  for image, reference in zip(images, setup.reference, strict=True)]
        rmse = math.sqrt(sum(s["rmse"] ** 2 for s in scores) / len(scores))
        row = {"variant": variant.name, "median_ms": timing.median_ms,
               "min_ms": timing.min_ms, "max_ms": timing.max_ms, "spread": timing.spread,
               "compile_s": timing.compile_s, "runs": timing.runs, "rmse": rmse,
               "psnr": psnr(rmse), "max_error": max(s["max_error"] for s in scores),
               "share_off": sum(s["share_off"] for s in scores) / len(scores),
               "iou": None, "note": variant.note}
        if setup.shadow_masks is not None:
            shadowed, reference_masks = setup.shadow_masks
            row["iou"] = sum(iou(shadowed(image, k), reference_masks[k])
                             for k, image in enumerate(images)) / len(images)
        rows.append(row)
    for row, front in zip(rows, pareto_front([r["median_ms"] for r in rows],
                                             [r["rmse"] for r in rows]), strict=True):
        row["pareto"] = front
    return {"name": technique.name, "title": technique.title, "lecture": technique.lecture,
            "scene": technique.scene, "reference": technique.reference,
            "reference_kind": REFERENCE_KIND, "frames": technique.frames,
            "setup_s": setup_s, "check": setup.check,
            "rows": rows, "_reference_image": setup.reference[0]}
