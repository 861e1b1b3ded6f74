"""Checks at the public boundary: every error names the parameter it is about.

The Numba stages do no bounds or NaN checks of their own, so every value that can reach
them passes through one of these functions first.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from .constants import NAMES


def _is_real(kind: type) -> bool:
    """True for Python and NumPy ints and floats. Bools, complex numbers, strings and
    Decimals are not: NumPy would turn True into 1.0 and "0.5" into 0.5, and drop an
    imaginary part, where GL's calls take only numbers."""
    return (issubclass(kind, (int, float, np.integer, np.floating))
            and not issubclass(kind, (bool, np.bool_)))


def finite_scalar(name: str, value) -> float:
    """``value`` as a finite float, else TypeError/ValueError naming ``name``."""
    if not _is_real(type(value)):
        raise TypeError(f"{name}: expected a real number, got {type(value).__name__}")
    try:
        value = float(value)
    except OverflowError:                               # an int beyond float64
        raise ValueError(f"{name}: must be finite, got {value}") from None
    if not np.isfinite(value):
        raise ValueError(f"{name}: must be finite, got {value}")
    return value


def positive_finite(name: str, value) -> float:
    value = finite_scalar(name, value)
    if value <= 0.0:
        raise ValueError(f"{name}: must be > 0, got {value}")
    return value


def unit_interval(name: str, value) -> float:
    """A finite float clamped to [0, 1], as GL clamps glClearColor and glDepthRange."""
    return min(max(finite_scalar(name, value), 0.0), 1.0)


def integer(name: str, value, minimum: int | None = None) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer, got {type(value).__name__}")
    value = int(value)
    if minimum is not None and value < minimum:
        raise ValueError(f"{name}: must be >= {minimum}, got {value}")
    return value


def boolean(name: str, value) -> bool:
    if not isinstance(value, (bool, np.bool_, int, np.integer)):
        raise TypeError(f"{name}: expected a boolean, got {type(value).__name__}")
    return bool(value)


def optional_callable(name: str, value):
    """``value`` if it is None or callable, else TypeError naming ``name``."""
    if value is not None and not callable(value):
        raise TypeError(f"{name}: expected a callable or None, got {type(value).__name__}")
    return value


def enum(name: str, value, allowed: Iterable[int]) -> int:
    """``value`` if it is one of the GL enumerants ``allowed``, else a ValueError."""
    allowed = tuple(allowed)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected a softpipe enum constant, got {type(value).__name__}")
    if int(value) not in allowed:
        names = ", ".join(NAMES.get(a, hex(a)) for a in allowed)
        raise ValueError(f"{name}: {value:#x} is not one of {names}")
    return int(value)


def real_array(name: str, value) -> np.ndarray:
    """``value`` as an array of ints or floats, any shape, else TypeError naming ``name``.

    An ndarray is returned as it is if its dtype is an integer or float one; a sequence
    is checked item by item (``_is_real``), so a bool, string, Decimal or complex
    number among numbers is refused instead of converted.
    """
    if not isinstance(value, np.ndarray):
        try:
            items = np.asarray(value, dtype=object)
        except (TypeError, ValueError):
            raise TypeError(f"{name}: expected an array of numbers, "
                            f"got {type(value).__name__}") from None
        for kind in set(map(type, items.flat)):
            if issubclass(kind, np.ndarray):            # 0-d arrays among numbers
                kind = next((item.dtype.type for item in items.flat if isinstance(
                    item, np.ndarray) and item.dtype.kind not in "iuf"), float)
            if not _is_real(kind):
                raise TypeError(f"{name}: expected real numbers, got {kind.__name__}")
        value = np.asarray(value)
        if value.dtype == object:                       # ints beyond int64
            try:
                value = value.astype(np.float64)
            except OverflowError:                       # an int beyond float64
                raise ValueError(f"{name}: must be finite, got an integer beyond "
                                 "float64") from None
    if value.dtype.kind not in "iuf":
        raise TypeError(f"{name}: expected real numbers, got dtype {value.dtype}")
    return value


def finite_vector(name: str, value, size: int | tuple[int, ...]) -> np.ndarray:
    """``value`` as a new finite float64 vector of ``size`` (or one of the sizes) entries:
    a copy, so that state set from an array does not change when the caller's does."""
    sizes = (size,) if isinstance(size, int) else size
    array = real_array(name, value).astype(np.float64)
    if array.ndim != 1 or array.shape[0] not in sizes:
        raise ValueError(f"{name}: expected {' or '.join(map(str, sizes))} numbers, "
                         f"got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: must be finite, got {array}")
    return array


def finite_matrix(name: str, matrix: np.ndarray, what: str = "matrix") -> np.ndarray:
    """``matrix`` if every entry is finite, else a ValueError naming ``name``: finite
    arguments can still overflow float64 (a frustum 1e-320 wide divides by 1e-320, a
    product of two 1e200 scales is 1e400), and an inf or NaN entry would reach every
    vertex of every later draw."""
    if not np.all(np.isfinite(matrix)):
        raise ValueError(f"{name}: the {what} would overflow float64 (an entry beyond "
                         f"{np.finfo(np.float64).max:.3g} or NaN)")
    return matrix


def float_array(name: str, value, shape: tuple) -> np.ndarray:
    """``value`` as a finite int or float array whose shape matches ``shape`` (not copied).

    ``shape`` entries are an int (that exact size), a tuple of ints (one of those
    sizes) or None (any size). An empty list stands for no rows, (0, k).
    """
    value = _no_rows(real_array(name, value), shape)
    _check_shape(name, value.shape, shape)
    if value.dtype.kind == "f" and not np.all(np.isfinite(value)):
        raise ValueError(f"{name}: contains NaN or infinite values")
    return value


def color_array(name: str, value, shape: tuple) -> np.ndarray:
    """Colours checked as by :func:`float_array`; unsigned integers are normalized by
    2^b - 1 to float64, as GL normalizes unsigned colour arrays (uint8 255 and uint16
    65535 are 1.0). Signed integers are refused (TypeError): GL would divide a GL_SHORT
    32767 to 1.0, but a list of Python ints is int64 as well, where [1, 0, 0] means red,
    so neither reading would be safe."""
    value = float_array(name, value, shape)
    if value.dtype.kind == "i":
        raise TypeError(f"{name}: signed integer colours ({value.dtype}) are ambiguous; give "
                        "floats in [0, 1] or unsigned integers (divided by 2^b - 1)")
    if value.dtype.kind == "u":
        return value / float(np.iinfo(value.dtype).max)
    return value


def index_array(name: str, value, vertex_count: int) -> np.ndarray:
    """Triangle indices: (T, 3) integers in [0, vertex_count), returned as int64; an
    empty list is no triangles (glDrawElements with count 0)."""
    value = np.asarray(value)
    if value.ndim == 1 and value.size == 0:
        value = np.empty((0, 3), dtype=np.int64)
    if not np.issubdtype(value.dtype, np.integer):
        raise TypeError(f"{name}: expected integer indices, got dtype {value.dtype}")
    _check_shape(name, value.shape, (None, 3))
    if value.size and (value.min() < 0 or value.max() >= vertex_count):
        raise ValueError(f"{name}: indices must lie in [0, {vertex_count}), "
                         f"got [{value.min()}, {value.max()}]")
    return value.astype(np.int64, copy=False)


def _no_rows(value: np.ndarray, shape: tuple) -> np.ndarray:
    """An empty 1-D array (what np.asarray makes of ``[]``) as zero rows of ``shape``:
    (0, k), k the first size its second entry allows; any other array unchanged."""
    if value.ndim != 1 or value.size or len(shape) != 2 or shape[0] not in (None, 0):
        return value
    width = shape[1][0] if isinstance(shape[1], tuple) else shape[1]
    return value.reshape(0, width)


def _check_shape(name: str, actual: tuple, expected: tuple) -> None:
    ok = len(actual) == len(expected) and all(
        e is None or (a in e if isinstance(e, tuple) else a == e)
        for a, e in zip(actual, expected, strict=True))
    if not ok:
        wanted = "(" + ", ".join("N" if e is None else str(e) for e in expected) + ")"
        raise ValueError(f"{name}: expected shape {wanted}, got {actual}")
