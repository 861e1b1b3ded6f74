"""Error metrics of an image against its reference, and the Pareto front of variants.

Images are (H, W, C) float arrays in [0, 1], top row first, as
:meth:`softpipe.Context.read_pixels_float` returns them; only the RGB channels are
scored, over a boolean (H, W) ``mask`` of the pixels that count (for an object on an
empty background: the pixels either image covers).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

OFF_BY = 1.0 / 255.0
"""The threshold of the ``share_off`` error (the share of pixels off by more): one step
of an 8-bit colour buffer."""


def _pair(image: np.ndarray, reference: np.ndarray, mask: np.ndarray | None):
    """The RGB values of both images inside ``mask``, as (P, 3) float64 arrays."""
    image, reference = np.asarray(image, np.float64), np.asarray(reference, np.float64)
    if image.ndim != 3 or image.shape[-1] < 3 or image.shape != reference.shape:
        raise ValueError(f"image, reference: expected two (H, W, C >= 3) arrays of one shape, "
                         f"got {image.shape} and {reference.shape}")
    if mask is None:
        mask = np.ones(image.shape[:2], dtype=bool)
    mask = np.asarray(mask)
    if mask.shape != image.shape[:2] or mask.dtype != bool:
        raise ValueError(f"mask: expected a boolean {image.shape[:2]} array, got "
                         f"{mask.dtype} {mask.shape}")
    return image[mask][:, :3], reference[mask][:, :3]


def image_errors(image: np.ndarray, reference: np.ndarray,
                 mask: np.ndarray | None = None) -> dict[str, float]:
    """RMSE, PSNR, max error and the share of pixels off by more than 1/255.

    ``rmse = sqrt(mean((image - reference)^2))`` over the masked pixels' RGB values;
    ``psnr = 20 log10(1 / rmse)`` dB (peak 1; infinite for identical images);
    ``max_error = max |image - reference|``; ``share_off`` = the fraction of masked
    pixels whose largest channel difference exceeds 1/255. An empty mask scores 0.
    """
    a, b = _pair(image, reference, mask)
    if len(a) == 0:
        return {"rmse": 0.0, "psnr": math.inf, "max_error": 0.0, "share_off": 0.0}
    difference = np.abs(a - b)
    rmse = float(np.sqrt(np.mean(difference**2)))
    return {"rmse": rmse, "psnr": psnr(rmse), "max_error": float(difference.max()),
            "share_off": float(np.mean(difference.max(axis=1) > OFF_BY + 1e-9))}


def psnr(rmse: float) -> float:
    """Peak signal-to-noise ratio in dB for a peak of 1: 20 log10(1 / rmse)."""
    return math.inf if rmse <= 0.0 else -20.0 * math.log10(rmse)


def iou(mask: np.ndarray, reference_mask: np.ndarray) -> float:
    """Intersection over union ``|A & B| / |A | B|`` of two boolean masks (1 if both empty)."""
    a, b = np.asarray(mask, dtype=bool), np.asarray(reference_mask, dtype=bool)
    if a.shape != b.shape:
        raise ValueError(f"mask, reference_mask: shapes differ, {a.shape} and {b.shape}")
    union = int(np.count_nonzero(a | b))
    return 1.0 if union == 0 else int(np.count_nonzero(a & b)) / union


def pareto_front(times: Sequence[float], errors: Sequence[float]) -> list[bool]:
    """For each variant, whether it is on the Pareto front of (time, error): no other
    variant is at least as fast and at least as accurate, and better in one of the two."""
    if len(times) != len(errors):
        raise ValueError(f"times, errors: lengths differ, {len(times)} and {len(errors)}")
    pairs = list(zip(times, errors, strict=True))
    return [not any(t2 <= t and e2 <= e and (t2 < t or e2 < e) for t2, e2 in pairs)
            for t, e in pairs]
