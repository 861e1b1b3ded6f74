"""Reading the uniforms of the lecture's programs, checked, by their Cg names.

The vertex programs call these first, so a missing, misshapen, non-finite or
out-of-range uniform raises a ``ValueError`` or ``TypeError`` that names it before any
vertex is transformed or fragment drawn. Each program's vertex side checks the uniforms
its fragment side reads, too.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..validation import finite_scalar, real_array


def _get(uniforms: Mapping[str, object], name: str):
    if name not in uniforms:
        raise ValueError(f"uniforms: the program needs {name!r}")
    return uniforms[name]


def scalar(uniforms: Mapping[str, object], name: str, minimum: float | None = None,
           strict: bool = False) -> float:
    """A finite float uniform, optionally >= ``minimum`` (> with ``strict``)."""
    value = finite_scalar(f"uniforms[{name!r}]", _get(uniforms, name))
    if minimum is not None and (value < minimum or (strict and value == minimum)):
        relation = ">" if strict else ">="
        raise ValueError(f"uniforms[{name!r}]: must be {relation} {minimum}, got {value}")
    return value


def array(uniforms: Mapping[str, object], name: str, shape: tuple[int, ...],
          positive: bool = False) -> np.ndarray:
    """A finite float64 uniform of exactly ``shape`` (all entries > 0 with ``positive``)."""
    result = real_array(f"uniforms[{name!r}]", _get(uniforms, name)).astype(np.float64)
    if result.shape != shape:
        raise ValueError(f"uniforms[{name!r}]: expected shape {shape}, got {result.shape}")
    if not np.all(np.isfinite(result)):
        raise ValueError(f"uniforms[{name!r}]: must be finite")
    if positive and not np.all(result > 0.0):
        raise ValueError(f"uniforms[{name!r}]: must be > 0, got {result}")
    return result
