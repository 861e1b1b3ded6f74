"""Timing a variant: one warm-up run (it compiles the fragment loops or loads them from
the disk cache), then ``repeat`` timed runs; the median per frame and its spread.

The compile time is reported apart: the warm-up run's wall time less the median run's,
i.e. what the first use costs beyond a warm run (Numba compiling, or loading from its
disk cache, the generated loops; mip chains and samplers built on first use).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

MIN_REPEAT = 5
"""The fewest timed runs a report row may rest on."""

MAX_REPEAT = 100
"""The most timed runs per variant: 100 make the median's standard error about an
eighth of one run's spread (1.25 / sqrt(100)), and a whole 256 x 256 report draws about
1.3 s per repeat, so 100 add a few minutes (a mistyped 10^9 would run for decades)."""


@dataclass(frozen=True)
class Timing:
    """Per-frame times of ``repeat`` runs of a variant, in milliseconds, and the first
    run's overhead in seconds.

    median_ms, min_ms, max_ms : per frame (a run's wall time / its frames)
    runs : number of timed runs (after the warm-up)
    compile_s : the warm-up run's wall time minus the median run's (>= 0)
    """

    median_ms: float
    min_ms: float
    max_ms: float
    runs: int
    compile_s: float

    @property
    def spread(self) -> float:
        """(max - min) / median of the timed runs: their relative spread."""
        return (self.max_ms - self.min_ms) / self.median_ms if self.median_ms > 0 else 0.0


Result = TypeVar("Result")


def measure(run: Callable[[], Result], repeat: int, frames: int = 1) -> tuple[Timing, Result]:
    """Time ``run()`` (which draws ``frames`` frames) after one warm-up call.

    Returns the :class:`Timing` and what the last run returned (its images), so scoring
    needs no extra render.
    """
    if not callable(run):
        raise TypeError(f"run: expected a callable, got {type(run).__name__}")
    if not isinstance(repeat, int) or not MIN_REPEAT <= repeat <= MAX_REPEAT:
        raise ValueError(f"repeat: {MIN_REPEAT}..{MAX_REPEAT} timed runs, got {repeat!r}")
    if not isinstance(frames, int) or frames < 1:
        raise ValueError(f"frames: a positive int, got {frames!r}")
    start = time.perf_counter()
    result = run()
    first = time.perf_counter() - start
    seconds = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = run()
        seconds.append(time.perf_counter() - start)
    median = statistics.median(seconds)
    per_frame = 1e3 / frames
    return Timing(median_ms=median * per_frame, min_ms=min(seconds) * per_frame,
                  max_ms=max(seconds) * per_frame, runs=repeat,
                  compile_s=max(first - median, 0.0)), result
