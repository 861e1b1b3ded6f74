"""Cg's standard-library functions that the lecture's programs call, for 3-vectors as
tuples (x, y, z), compiled with Numba so fragment programs call them per fragment and
vertex programs through :func:`per_vertex` (one implementation for both).

The Cg Tutorial, appendix E (standard library) and chapter 7; the lecture's sections 1b,
3b and 3c. Where Cg or the slides leave a result undefined, these return a finite value:

- ``normalize`` of the zero vector (or of one with a NaN component) is the zero vector
  (Cg's rsqrt(0) would give NaN); it scales by the largest component first, so lengths
  from 1e-300 to 1e300 and infinite components normalize;
- ``refract`` under total internal reflection is the zero vector, as Cg's
  ``T * (cosT2 > 0)``; at cosT2 = 0 exactly (the critical angle) too;
- ``refract``, ``refract_slide`` and ``fresnel_exact`` evaluate cosT2 = 1 - eta^2 (1 -
  cosI^2) as ``(1 - eta)(1 + eta) + (eta cosI)^2``, the same number without the
  cancellation of 1 - cosI^2 at grazing incidence: written literally it rounds to 0 for
  ``|I.N| < 1e-8`` when eta = 1 (T = 0 instead of I), here eta = 1 gives T = I exactly
  (docs/stability.md);
- ``fresnel_empirical`` raises a base that rounds below zero to 0, not to NaN.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def dot(a, b) -> float:
    """dot(a, b) of two 3-tuples."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, error_model="numpy")
def normalize(v):
    """``v / |v|`` without overflow or underflow: scaled by the largest ``|component|`` first (an
    infinite component counts as +-1, the finite ones then as 0). The zero vector for
    v = 0 or a NaN component."""
    x, y, z = v[0], v[1], v[2]
    if x != x or y != y or z != z:
        return (0.0, 0.0, 0.0)
    scale = max(abs(x), abs(y), abs(z))
    if scale == 0.0:
        return (0.0, 0.0, 0.0)
    if scale == math.inf:
        x = 0.0 if abs(x) < scale else math.copysign(1.0, x)
        y = 0.0 if abs(y) < scale else math.copysign(1.0, y)
        z = 0.0 if abs(z) < scale else math.copysign(1.0, z)
        scale = 1.0
    x, y, z = x / scale, y / scale, z / scale
    inv = 1.0 / math.sqrt(x * x + y * y + z * z)
    return (x * inv, y * inv, z * inv)


@njit(cache=True, error_model="numpy")
def reflect(i, n):
    """reflect(I, N) = I - 2 (N . I) N (slide 1b; N unit length)."""
    k = 2.0 * dot(n, i)
    return (i[0] - k * n[0], i[1] - k * n[1], i[2] - k * n[2])


@njit(cache=True, error_model="numpy")
def cos_t_squared(eta: float, eta_cos_i: float) -> float:
    """cosT^2 = 1 - eta^2 (1 - cosI^2) as (1 - eta)(1 + eta) + (eta cosI)^2: equal in exact
    arithmetic, but 1 - cosI^2 loses cosI^2 when ``|cosI| < 1e-8``, so the literal form
    rounds to 0 (total internal reflection) at grazing incidence even for eta = 1. Here
    eta = 1 gives (eta cosI)^2 exactly, whose square root is ``|cosI|`` (IEEE sqrt)."""
    return (1.0 - eta) * (1.0 + eta) + eta_cos_i * eta_cos_i


@njit(cache=True, error_model="numpy")
def refract(i, n, eta: float):
    """Cg's refract(I, N, etaRatio), I and N unit length (slide 3b):

    cosI = -I . N;  cosT2 = 1 - eta^2 (1 - cosI^2);
    T = eta I + (eta cosI - sqrt(``|cosT2|``)) N;  return T * (cosT2 > 0).

    cosT2 is evaluated by :func:`cos_t_squared` (eta = 1 gives T = I exactly).
    """
    cos_i = -dot(i, n)
    cos_t2 = cos_t_squared(eta, eta * cos_i)
    if not cos_t2 > 0.0:                                   # total internal reflection
        return (0.0, 0.0, 0.0)
    k = eta * cos_i - math.sqrt(cos_t2)
    return (eta * i[0] + k * n[0], eta * i[1] + k * n[1], eta * i[2] + k * n[2])


@njit(cache=True, error_model="numpy")
def refract_slide(i, n, r: float):
    """The slide's form t = r i + (w - k) n, w = -(i . n) r, k = sqrt(1 + (w - r)(w + r)).

    Algebraically Cg's refract: k^2 = 1 - r^2 (1 - (i.n)^2) = cosT2. Where the radicand is
    negative (total internal reflection; the slide would take sqrt of a negative number)
    the zero vector, as Cg. The radicand 1 + (w - r)(w + r) is evaluated as
    (1 - r)(1 + r) + w^2 (:func:`cos_t_squared`): the slide's grouping rounds it to 0 at
    grazing incidence when r is near 1 (w - r and w + r lose w).
    """
    w = -dot(i, n) * r
    radicand = cos_t_squared(r, w)
    if not radicand > 0.0:
        return (0.0, 0.0, 0.0)
    k = math.sqrt(radicand)
    return (r * i[0] + (w - k) * n[0], r * i[1] + (w - k) * n[1], r * i[2] + (w - k) * n[2])


@njit(cache=True, error_model="numpy")
def refract_small_angle(i, n, c: float):
    """The slide's approximation for small incidence angles: t = normalize(-c n + i)
    (c about 1 for water)."""
    return normalize((i[0] - c * n[0], i[1] - c * n[1], i[2] - c * n[2]))


@njit(cache=True, error_model="numpy")
def fresnel_empirical(i, n, bias: float, scale: float, power: float, clamp: bool) -> float:
    """bias + scale (1 + I . N)^power (slide 3c), clamped to [0, 1] if ``clamp`` (the
    slide's reflectionCoefficient; Cg's vertex program C7E5v leaves it unclamped).
    A base that rounds below 0 at grazing incidence counts as 0: no NaN from pow."""
    base = max(1.0 + dot(i, n), 0.0)
    value = bias + scale * base**power
    return min(max(value, 0.0), 1.0) if clamp else value


@njit(cache=True, error_model="numpy")
def fresnel_exact(i, n, eta: float) -> float:
    """Reflectance of unpolarized light at a dielectric interface (the Fresnel
    equations), eta = n1 / n2, I and N unit length: (R_s + R_p) / 2 with
    R_s = ((eta cosI - cosT) / (eta cosI + cosT))^2,
    R_p = ((eta cosT - cosI) / (eta cosT + cosI))^2; 1 under total internal reflection
    (cosT2 <= 0, by :func:`cos_t_squared`: eta = 1 gives 0 for any cosI > 0)."""
    cos_i = min(abs(dot(i, n)), 1.0)
    cos_t2 = cos_t_squared(eta, eta * cos_i)
    if not cos_t2 > 0.0:
        return 1.0
    cos_t = math.sqrt(cos_t2)
    rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    rp = (eta * cos_t - cos_i) / (eta * cos_t + cos_i)
    return 0.5 * (rs * rs + rp * rp)


@njit(cache=True, error_model="numpy")
def lerp(a, b, t: float):
    """lerp(a, b, t) = a + t (b - a) of two 4-tuples (colours)."""
    return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]),
            a[2] + t * (b[2] - a[2]), a[3] + t * (b[3] - a[3]))


# The row loops are inlined into one cached kernel per function: a cached Numba function
# that receives another jitted function as an argument misses its disk cache and
# compiles again in every process (numba issue 9237).

@njit(inline="always")
def _rows_of_one(function, a):
    out = np.empty((a.shape[0], 3))
    for row in range(a.shape[0]):
        out[row] = function((a[row, 0], a[row, 1], a[row, 2]))
    return out


@njit(inline="always")
def _rows_of_two(function, a, b):
    out = np.empty((a.shape[0], 3))
    for row in range(a.shape[0]):
        out[row] = function((a[row, 0], a[row, 1], a[row, 2]), (b[row, 0], b[row, 1], b[row, 2]))
    return out


@njit(inline="always")
def _rows_of_three(function, a, b, scalar):
    out = np.empty((a.shape[0], 3))
    for row in range(a.shape[0]):
        out[row] = function((a[row, 0], a[row, 1], a[row, 2]), (b[row, 0], b[row, 1], b[row, 2]),
                            scalar[row])
    return out


@njit(cache=True, error_model="numpy")
def _normalize_rows(a):
    return _rows_of_one(normalize, a)


@njit(cache=True, error_model="numpy")
def _reflect_rows(a, b):
    return _rows_of_two(reflect, a, b)


@njit(cache=True, error_model="numpy")
def _refract_rows(a, b, scalar):
    return _rows_of_three(refract, a, b, scalar)


@njit(cache=True, error_model="numpy")
def _refract_slide_rows(a, b, scalar):
    return _rows_of_three(refract_slide, a, b, scalar)


@njit(cache=True, error_model="numpy")
def _refract_small_angle_rows(a, b, scalar):
    return _rows_of_three(refract_small_angle, a, b, scalar)


_CACHED_ROWS: dict[Callable, Callable[..., np.ndarray]] = {
    normalize: _normalize_rows, reflect: _reflect_rows, refract: _refract_rows,
    refract_slide: _refract_slide_rows, refract_small_angle: _refract_small_angle_rows}
"""The functions the lecture's vertex programs apply per vertex, each with its cached
kernel; any other function goes through the generic loop, compiled once per process."""


def per_vertex(function, a: np.ndarray, b: np.ndarray | None = None, scalar=None) -> np.ndarray:
    """A 3-vector function of one or two vectors (and a scalar) applied to N rows at once,
    for vertex programs: ``per_vertex(normalize, N)``, ``per_vertex(reflect, I, N)``,
    ``per_vertex(refract, I, N, eta)``. The same compiled code a fragment program runs,
    so per-vertex and per-fragment variants differ only in where they are evaluated.

    Parameters
    ----------
    function : Numba function of one or two 3-tuples (and a float) returning a 3-tuple
    a, b : (N, 3) float arrays
        The rows of the first and (if given) second vector argument.
    scalar : float or (N,) floats, optional
        The third argument (with ``b`` only), broadcast to every row.

    Returns
    -------
    (N, 3) float64
    """
    a = np.ascontiguousarray(a, dtype=np.float64)
    cached = _CACHED_ROWS.get(function)
    if b is None:
        return (cached or partial(_rows_of_one, function))(a)
    b = np.ascontiguousarray(b, dtype=np.float64)
    if scalar is None:
        return (cached or partial(_rows_of_two, function))(a, b)
    scalar = np.broadcast_to(np.asarray(scalar, dtype=np.float64), (len(a),))
    return (cached or partial(_rows_of_three, function))(a, b, np.ascontiguousarray(scalar))
