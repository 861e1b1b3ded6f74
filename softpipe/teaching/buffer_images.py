"""Buffers as pictures: depth as greyscale, stencil as a palette, and a strip of the
snapshots of a step-through (one column per step; colour, depth, stencil rows), as
NumPy RGB images that ``imageio`` writes as PNG. No plotting library is needed.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .step_through import Step

BUFFERS = ("color", "depth", "stencil")


def _palette() -> np.ndarray:
    """(256, 3) uint8: stencil 0 black, then hues a golden angle apart, so neighbouring
    values (1, 2, 3: what INCR writes) get clearly different colours."""
    hue = (np.arange(256) * 0.618033988749895) % 1.0
    channels = np.stack([hue, hue + 2 / 3, hue + 1 / 3], axis=1) % 1.0
    rgb = np.clip(np.abs(channels * 6.0 - 3.0) - 1.0, 0.0, 1.0)     # HSV with S = V = 1
    palette = np.rint(rgb * 225.0 + 30.0).astype(np.uint8)
    palette[0] = 0
    return palette


STENCIL_PALETTE = _palette()


def stencil_image(stencil: np.ndarray) -> np.ndarray:
    """Stencil values as colours, through ``STENCIL_PALETTE``.

    Parameters
    ----------
    stencil : (H, W) uint8
        As ``Context.read_stencil`` returns it.

    Returns
    -------
    (H, W, 3) uint8
        RGB; 0 is black.
    """
    stencil = np.asarray(stencil)
    if stencil.ndim != 2 or stencil.dtype != np.uint8:
        raise ValueError(f"stencil: expected an (H, W) uint8 array, got {stencil.dtype} "
                         f"{stencil.shape}")
    return STENCIL_PALETTE[stencil]


def depth_image(depth: np.ndarray, window: tuple[float, float] | None = None) -> np.ndarray:
    """Window depth as grey: ``window[0]`` black, ``window[1]`` white, linear between and
    clamped. The default window runs from the nearest depth to 1.0 (a perspective depth
    buffer is mostly near 1: a fixed 0..1 looks all white).

    Parameters
    ----------
    depth : (H, W) float
        As ``Context.read_depth`` returns it.
    window : (float, float), optional
        The depths shown black and white (``depth_window`` of several buffers to
        share one scale).

    Returns
    -------
    (H, W, 3) uint8
        RGB grey.
    """
    depth = np.asarray(depth, dtype=np.float64)
    if depth.ndim != 2:
        raise ValueError(f"depth: expected an (H, W) array, got shape {depth.shape}")
    lo, hi = depth_window([depth]) if window is None else window
    grey = np.clip((depth - lo) / (hi - lo), 0.0, 1.0) if hi > lo else np.ones_like(depth)
    return np.repeat(np.rint(grey * 255.0).astype(np.uint8)[..., None], 3, axis=2)


def depth_window(depths: Sequence[np.ndarray]) -> tuple[float, float]:
    """(nearest depth of all, 1.0): one grey scale for several depth buffers."""
    lo = min((float(np.min(d)) for d in depths if np.size(d)), default=0.0)
    return (lo, 1.0) if lo < 1.0 else (0.0, 1.0)


def snapshot_strip(steps: Sequence[Step], buffers: Sequence[str] = BUFFERS,
                   gap: int = 4) -> np.ndarray:
    """One image of the steps that have snapshots: a column per step, a row per buffer in
    ``buffers``, ``gap`` white pixels between them. Depth shares one grey scale
    (``depth_window``).

    Parameters
    ----------
    steps : sequence of Step
        A :class:`~softpipe.teaching.Recorder`'s ``steps``; those without a snapshot are
        left out.
    buffers : sequence of "color", "depth", "stencil"
    gap : int
        White pixels between tiles (>= 0).

    Returns
    -------
    (R H + (R - 1) gap, C W + (C - 1) gap, 3) uint8
        RGB, top row first, for R buffers and C shown steps of H x W pixels.
    """
    unknown = [b for b in buffers if b not in BUFFERS]
    if unknown or not buffers:
        raise ValueError(f"buffers: expected some of {BUFFERS}, got {tuple(buffers)}")
    gap = int(gap)
    if gap < 0:
        raise ValueError(f"gap: must be >= 0, got {gap}")
    shown = [step for step in steps if step.color is not None]
    if not shown:
        raise ValueError("steps: none has a snapshot")
    window = depth_window([step.depth for step in shown])  # type: ignore[misc]  # see _tile
    rows = []
    for buffer in buffers:
        tiles = [_tile(step, buffer, window) for step in shown]
        rows.append(_join(tiles, gap, axis=1))
    return _join(rows, gap, axis=0)


def save_strip(path, steps: Sequence[Step], buffers: Sequence[str] = BUFFERS,
               gap: int = 4) -> None:
    """Write :func:`snapshot_strip` of ``steps`` (same parameters) to ``path`` as a PNG,
    through imageio."""
    import imageio.v3 as iio
    iio.imwrite(path, snapshot_strip(steps, buffers, gap))


def _tile(step: Step, buffer: str, window: tuple[float, float]) -> np.ndarray:
    assert step.color is not None and step.depth is not None and step.stencil is not None
    if buffer == "color":
        return step.color[..., :3]
    if buffer == "depth":
        return depth_image(step.depth, window)
    return stencil_image(step.stencil)


def _join(images: list[np.ndarray], gap: int, axis: int) -> np.ndarray:
    """Images side by side (axis 1) or stacked (axis 0) with white gaps."""
    shape = list(images[0].shape)
    shape[axis] = gap
    spacer = np.full(shape, 255, dtype=np.uint8)
    parts = [images[0]]
    for image in images[1:]:
        parts += [spacer, image]
    return np.concatenate(parts, axis=axis)
