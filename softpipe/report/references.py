"""Ground truths for the report, independent of the rasterizer under test.

Everything here is float64 NumPy that shares no code with softpipe's pipeline or
samplers: camera rays are generated from the camera's basis, surfaces are intersected
analytically (sphere, planes) or by ray casting against triangles (Moller-Trumbore), and
the environment is a closed-form function of direction, so "looked up with a
reference-quality filter" means evaluated exactly. Each pixel averages ``samples`` x
``samples`` stratified rays (16 by default: 16x supersampling).

- :func:`environment`: the environment at infinity (after the procedural courtyard of
  :mod:`softpipe.lecture.environment`, seen from its centre, in closed form);
- :func:`sphere_image`: per-pixel ray-sphere intersection shaded by a function of the
  view ray and the exact normal (mirror: exact reflection, glass: Snell refraction at the
  first interface, Fresnel, dispersion), exact because the environment is at infinity;
- :func:`plane_hits`, :func:`plane_footprints`: ray-plane intersection with per-sample
  texture coordinates and their footprint (for the texture-filtering reference and the
  bump-mapped wall);
- :func:`cast`: the nearest triangle hit by rays through one common point (the eye, the
  mirrored eye, the light), for the planar mirror and the projected shadow.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..lecture.environment import SUN_DIRECTION, WALL_COLORS

DEFAULT_SAMPLES = 4
"""Rays per pixel side: 4 x 4 = 16 per pixel."""


# -- camera ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Camera:
    """A gluLookAt + gluPerspective camera over a ``width`` x ``height`` window.

    Pixel (i, j) (window coordinates, origin lower left) has its centre at
    (i + 1/2, j + 1/2); NDC ``x = 2 x_w / width - 1``; the ray through NDC (x, y) is
    ``normalize(f + x tan(fovy/2) aspect s + y tan(fovy/2) u)`` with gluLookAt's basis
    ``f = normalize(center - eye)``, ``s = normalize(f x up)``, ``u = s x f``.
    """

    eye: tuple[float, float, float]
    center: tuple[float, float, float]
    up: tuple[float, float, float]
    fovy: float
    width: int
    height: int

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(f, s, u): forward, right and up unit vectors."""
        eye = np.asarray(self.eye, np.float64)
        f = np.asarray(self.center, np.float64) - eye
        f /= np.linalg.norm(f)
        s = np.cross(f, np.asarray(self.up, np.float64))
        s /= np.linalg.norm(s)
        return f, s, np.cross(s, f)

    def _scale(self) -> tuple[float, float]:
        tan_half = math.tan(math.radians(self.fovy) / 2.0)
        return tan_half * self.width / self.height, tan_half

    def window_rays(self, samples: int, rows: slice | None = None,
                    shift: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
        """Unit ray directions on the supersampled grid, **bottom row first** (window
        order): ``[b, a]`` is the ray through window point ((a + 1/2 + shift_x)/samples,
        (b + 1/2 + shift_y)/samples); (height * samples, width * samples, 3)."""
        f, s, u = self.basis()
        sx, sy = self._scale()
        rows = rows or slice(0, self.height * samples)
        ys = (np.arange(rows.start, rows.stop) + 0.5 + shift[1]) / samples
        xs = (np.arange(self.width * samples) + 0.5 + shift[0]) / samples
        ndc_x = 2.0 * xs / self.width - 1.0
        ndc_y = 2.0 * ys / self.height - 1.0
        d = (f + (ndc_x * sx)[None, :, None] * s + (ndc_y * sy)[:, None, None] * u)
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    def window_points(self, points: np.ndarray) -> np.ndarray:
        """Window coordinates (..., 2) of world points (..., 3); NaN behind the eye."""
        f, s, u = self.basis()
        sx, sy = self._scale()
        rel = np.asarray(points, np.float64) - np.asarray(self.eye, np.float64)
        depth = rel @ f
        with np.errstate(divide="ignore", invalid="ignore"):
            x = (rel @ s) / (depth * sx)
            y = (rel @ u) / (depth * sy)
        out = np.stack([(x + 1.0) * self.width / 2.0, (y + 1.0) * self.height / 2.0], -1)
        out[depth <= 1e-12] = np.nan
        return out


def resolve(window_samples: np.ndarray, samples: int) -> np.ndarray:
    """Average each pixel's ``samples`` x ``samples`` block of a bottom-row-first grid
    (H s, W s, C) and return the (H, W, C) image top row first."""
    hs, ws = window_samples.shape[:2]
    blocks = window_samples.reshape(hs // samples, samples, ws // samples, samples, -1)
    return np.ascontiguousarray(blocks.mean(axis=(1, 3))[::-1])


def _check_samples(samples: int) -> int:
    if not isinstance(samples, int) or samples < 1:
        raise ValueError(f"samples: a positive int (rays per pixel side), got {samples!r}")
    return samples


# -- the environment -------------------------------------------------------------------
HORIZON, ZENITH = np.array([0.85, 0.9, 1.0]), np.array([0.15, 0.35, 0.85])
SUN_COLOR = np.array([1.0, 0.95, 0.7])
SUN_COS = math.cos(math.atan(2.5 / 30.0))
_HALF, _GROUND, _TOP = 8.0, -1.0, 2.5
_WALL_ALONG = {"+x": (2, 1.0), "-x": (2, -1.0), "+z": (0, -1.0), "-z": (0, 1.0)}
"""Per wall: the coordinate that grows from its left end to its right end seen from the
origin, and its sign."""


def environment(directions: np.ndarray) -> np.ndarray:
    """The report's environment at infinity: RGB (..., 3) of unit directions (..., 3).

    The courtyard of the procedural environment seen from its centre: the ground y = -1
    a checker of 1-unit cells (0.75 / 0.35 grey) inside walls at x, z = +-8 from y = -1
    to 2.5, coloured +X red, -X cyan, +Z green, -Z yellow and brightening from 0.55 to
    1 from their left to their right ends; above them a sky from a pale horizon to a
    blue zenith (``mix = elevation^0.6``) and a sun disk of angular radius
    atan(2.5 / 30) around ``SUN_DIRECTION``. A function of direction only.
    """
    d = np.asarray(directions, np.float64)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    mix = np.clip(y, 0.0, 1.0)[..., None] ** 0.6
    rgb = HORIZON * (1.0 - mix) + ZENITH * mix
    rgb = np.where((d @ SUN_DIRECTION >= SUN_COS)[..., None], SUN_COLOR, rgb)
    with np.errstate(divide="ignore", invalid="ignore"):
        reach = _HALF / np.maximum(np.abs(x), np.abs(z))           # to the walls
        height = y * reach
        wall = (height >= _GROUND) & (height <= _TOP)
        for axis, (along, sign) in _WALL_ALONG.items():
            component = x if axis[1] == "x" else z
            major = (np.abs(x) >= np.abs(z)) if axis[1] == "x" else (np.abs(z) > np.abs(x))
            on = wall & major & ((component > 0) == (axis[0] == "+"))
            s = sign * d[..., along] * reach
            shade = 0.55 + 0.45 * (s + _HALF) / (2 * _HALF)
            rgb = np.where(on[..., None], shade[..., None] * np.array(WALL_COLORS[axis]), rgb)
        t = _GROUND / np.where(y < 0.0, y, -np.inf)                 # to the ground
        gx, gz = x * t, z * t
        ground = (y < 0.0) & (np.abs(gx) <= _HALF) & (np.abs(gz) <= _HALF)
    dark = ((np.floor(gx) + np.floor(gz)) % 2 == 1)
    shade = np.where(dark, 0.35, 0.75)
    checker = np.stack([shade, shade, 0.95 * shade], axis=-1)
    return np.where(ground[..., None], checker, rgb)


# -- the sphere ------------------------------------------------------------------------
def reflect(i: np.ndarray, n: np.ndarray) -> np.ndarray:
    """I - 2 (N.I) N over the last axis (exact mirror reflection)."""
    return i - 2.0 * np.sum(n * i, axis=-1, keepdims=True) * n


def snell(i: np.ndarray, n: np.ndarray, eta: float) -> np.ndarray:
    """The refracted unit direction by Snell's law n1 sin(theta1) = n2 sin(theta2),
    ``eta = n1 / n2``, unit I toward the surface, unit N against it:
    ``T = eta I + (eta cos_i - cos_t) N``, ``cos_t = sqrt(1 - eta^2 (1 - cos_i^2))``;
    the reflected direction under total internal reflection."""
    cos_i = -np.sum(i * n, axis=-1, keepdims=True)
    cos_t2 = 1.0 - eta * eta * (1.0 - cos_i * cos_i)
    t = eta * i + (eta * cos_i - np.sqrt(np.maximum(cos_t2, 0.0))) * n
    return np.where(cos_t2 > 0.0, t, reflect(i, n))


def fresnel(i: np.ndarray, n: np.ndarray, eta: float) -> np.ndarray:
    """Unpolarized Fresnel reflectance (R_s + R_p) / 2 at a dielectric interface, (..., 1);
    1 under total internal reflection."""
    cos_i = np.minimum(np.abs(np.sum(i * n, axis=-1, keepdims=True)), 1.0)
    cos_t2 = 1.0 - eta * eta * (1.0 - cos_i * cos_i)
    cos_t = np.sqrt(np.maximum(cos_t2, 0.0))
    rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    rp = (eta * cos_t - cos_i) / (eta * cos_t + cos_i)
    return np.where(cos_t2 > 0.0, 0.5 * (rs * rs + rp * rp), 1.0)


Shade = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""shade(view rays (M, 3), unit normals (M, 3)) -> RGB (M, 3)."""


def mirror_shade(i: np.ndarray, n: np.ndarray) -> np.ndarray:
    """A perfect mirror: the environment along reflect(I, N)."""
    return environment(reflect(i, n))


def glass_shade(eta: float) -> Shade:
    """The first interface of glass (``eta`` = n_air / n_glass): the environment along
    the exact refracted ray."""
    return lambda i, n: environment(snell(i, n, eta))


def fresnel_shade(eta: float) -> Shade:
    """Refraction and reflection mixed by the exact Fresnel reflectance F:
    ``(1 - F) env(T) + F env(R)``."""
    def shade(i, n):
        f = fresnel(i, n, eta)
        return (1.0 - f) * environment(snell(i, n, eta)) + f * environment(reflect(i, n))
    return shade


def dispersion_shade(etas: tuple[float, float, float], eta_fresnel: float) -> Shade:
    """Chromatic dispersion: channel c refracted with ``etas[c]``, mixed with the
    reflection by the exact Fresnel reflectance at ``eta_fresnel``."""
    def shade(i, n):
        refracted = np.stack([environment(snell(i, n, eta))[:, c]
                              for c, eta in enumerate(etas)], axis=-1)
        f = fresnel(i, n, eta_fresnel)
        return (1.0 - f) * refracted + f * environment(reflect(i, n))
    return shade


def sphere_image(camera: Camera, shade: Shade, center=(0.0, 0.0, 0.0), radius: float = 1.0,
                 samples: int = DEFAULT_SAMPLES, dtype=np.float64) -> np.ndarray:
    """The sphere ``|p - c| = r`` on an empty (0, 0, 0, 0) background: (H, W, 4) top row
    first, RGB the mean of ``shade`` over the rays that hit (0 for those that miss),
    alpha the share of rays that hit. Nearer root of ``|o + t d - c|^2 = r^2``, exact
    normal ``(p - c) / r``. ``dtype`` float32 repeats the geometry in single precision
    (a second computation)."""
    samples = _check_samples(samples)
    center = np.asarray(center, np.float64)
    out = np.zeros((camera.height * samples, camera.width * samples, 4))
    eye = np.asarray(camera.eye, np.float64)
    chunk = max(1, 2**19 // (camera.width * samples))
    for start in range(0, camera.height * samples, chunk):
        rows = slice(start, min(start + chunk, camera.height * samples))
        d = camera.window_rays(samples, rows).astype(dtype)
        oc = (eye - center).astype(dtype)
        b = d @ oc
        disc = b * b - (oc @ oc - dtype(radius) ** 2)
        t = -b - np.sqrt(np.maximum(disc, 0.0))
        hit = (disc >= 0.0) & (t > 0.0)
        p = oc + t[..., None] * d
        n = p[hit] / dtype(radius)
        n = n / np.linalg.norm(n, axis=-1, keepdims=True)
        block = out[rows]
        block[hit, :3] = shade(d[hit].astype(np.float64), n.astype(np.float64))
        block[hit, 3] = 1.0
    return resolve(out, samples)


# -- planes ----------------------------------------------------------------------------
def plane_hits(camera: Camera, samples: int, point, normal,
               shift: tuple[float, float] = (0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """Where each supersampled ray (moved by ``shift`` sub-pixels) meets the plane
    ``(p - point) . normal = 0``: window-order points (Hs, Ws, 3) and a mask of the rays
    that meet it in front of the eye."""
    samples = _check_samples(samples)
    d = camera.window_rays(samples, shift=shift)
    eye = np.asarray(camera.eye, np.float64)
    normal = np.asarray(normal, np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((np.asarray(point, np.float64) - eye) @ normal) / (d @ normal)
    hit = np.isfinite(t) & (t > 0.0)
    return eye + np.where(hit, t, 0.0)[..., None] * d, hit


def plane_footprints(camera: Camera, samples: int, point, normal,
                     uv: Callable[[np.ndarray], np.ndarray]):
    """Per supersampled ray: the plane point, its texture coordinates ``uv(points)`` and
    the two edge vectors (in uv) of its sub-pixel's footprint, from the hits half a
    sub-pixel to either side in x and in y (the perspective map's local linearization).

    Returns (points (Hs, Ws, 3), uv (Hs, Ws, 2), e_x (Hs, Ws, 2), e_y (Hs, Ws, 2), hit).
    """
    points, hit = plane_hits(camera, samples, point, normal)
    left, right, below, above = (uv(plane_hits(camera, samples, point, normal, shift)[0])
                                 for shift in ((-0.5, 0.0), (0.5, 0.0), (0.0, -0.5),
                                               (0.0, 0.5)))
    return points, uv(points), right - left, above - below, hit


def box_filtered_waves(uv: np.ndarray, e_x: np.ndarray, e_y: np.ndarray,
                       waves: np.ndarray) -> np.ndarray:
    """The exact mean of a sum of plane waves over each parallelogram footprint.

    ``waves`` (K, 6): per wave (channel, amplitude, k_u, k_v, phase, unused) for
    ``a cos(2 pi (k . uv) + phase)``; the mean over the parallelogram uv + [-1/2, 1/2]
    e_x + [-1/2, 1/2] e_y of one wave is its value at the centre times
    ``sinc(k . e_x) sinc(k . e_y)`` (``sinc(x) = sin(pi x) / (pi x)``). Returns
    (..., 3): 0.5 plus the waves of each channel.
    """
    out = np.full((*uv.shape[:-1], 3), 0.5)
    for channel, amplitude, ku, kv, phase, _ in waves:
        k = np.array([ku, kv])
        value = amplitude * np.cos(2.0 * np.pi * (uv @ k) + phase)
        out[..., int(channel)] += value * np.sinc(e_x @ k) * np.sinc(e_y @ k)
    return out


# -- ray casting against triangles -----------------------------------------------------
def cast(camera: Camera, samples: int, origin, targets: np.ndarray, triangles: np.ndarray,
         t_range: tuple[float, float], through_plane_y: float | None = None):
    """The nearest triangle hit by each ray ``origin + t (target - origin)``, t in
    ``t_range`` (exclusive), by Moller-Trumbore in float64.

    The rays share one point, ``origin``, and are laid out on the camera's supersampled
    window grid: ``targets`` (Hs, Ws, 3), window order (NaN where a ray does not exist).
    A triangle can only be hit by the rays of its footprint on that grid, found by
    projecting its vertices from ``origin``: through the camera when the targets are the
    camera's own rays (``through_plane_y=None``), or onto the plane y =
    ``through_plane_y`` that holds the targets and then through the camera (the mirrored
    eye's rays through floor points, the light's segments to ground points). Triangles
    whose footprint cannot be bounded that way are tested against every ray.

    Returns (t (Hs, Ws), index (Hs, Ws) int, -1 where nothing is hit).
    """
    samples = _check_samples(samples)
    origin = np.asarray(origin, np.float64)
    triangles = np.asarray(triangles, np.float64)
    hs, ws = targets.shape[:2]
    directions = targets - origin
    vertices = triangles
    if through_plane_y is not None:
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = (through_plane_y - origin[1]) / (triangles[..., 1] - origin[1])
        vertices = origin + (triangles - origin) * np.where(scale > 0, scale, np.nan)[..., None]
    window = camera.window_points(vertices) * samples - 0.5                 # sample index
    unbounded = np.any(np.isnan(window), axis=(1, 2))
    window[unbounded] = 0.0
    lo = np.floor(window.min(axis=1)) - 1
    hi = np.ceil(window.max(axis=1)) + 2
    lo[unbounded], hi[unbounded] = 0, (ws, hs)
    lo = np.clip(lo, 0, (ws, hs)).astype(np.int64)
    hi = np.clip(hi, 0, (ws, hs)).astype(np.int64)
    # footprints in groups of one window shape (powers of two wide and high)
    shape = 2 ** np.ceil(np.log2(np.maximum(hi - lo, 1))).astype(np.int64)
    keep = np.all(hi > lo, axis=1)
    best_t = np.full(hs * ws, np.inf)
    best_index = np.full(hs * ws, -1, dtype=np.int64)
    windows = shape[keep]
    for side_x, side_y in np.unique(windows, axis=0):
        group = np.flatnonzero(keep & (shape[:, 0] == side_x) & (shape[:, 1] == side_y))
        per_call = max(1, 2**20 // (side_x * side_y))
        for start in range(0, len(group), per_call):
            _cast_group(group[start:start + per_call], (side_x, side_y), lo, triangles,
                        origin, directions, t_range, best_t, best_index, hs, ws)
    best_index[~np.isfinite(best_t)] = -1
    return best_t.reshape(hs, ws), best_index.reshape(hs, ws)


def _cast_group(group, window, lo, triangles, origin, directions, t_range, best_t,
                best_index, hs, ws):
    """Moller-Trumbore for ``group`` triangles against the rays of their footprints'
    ``window`` (width, height) from the corners ``lo``; keeps the nearest t per ray.

    With the common origin o the per-pair work is three dot products with d: for
    e1 = v1 - v0, e2 = v2 - v0, s = o - v0, q = s x e1: det = d . (e2 x e1),
    u = d . (e2 x s) / det, v = d . q / det, t = (e2 . q) / det.
    """
    xs = lo[group, 0][:, None] + np.arange(window[0])                  # (G, X)
    ys = lo[group, 1][:, None] + np.arange(window[1])                  # (G, Y)
    inside = (xs[:, None, :] < ws) & (ys[:, :, None] < hs)             # (G, Y, X)
    xs, ys = np.minimum(xs, ws - 1), np.minimum(ys, hs - 1)
    d = directions[ys[:, :, None], xs[:, None, :]]                      # (G, Y, X, 3)
    v0 = triangles[group, 0]
    e1, e2 = triangles[group, 1] - v0, triangles[group, 2] - v0
    s = origin - v0
    q = np.cross(s, e1)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / np.einsum("gyxk,gk->gyx", d, np.cross(e2, e1))
        u = np.einsum("gyxk,gk->gyx", d, np.cross(e2, s)) * inv
        v = np.einsum("gyxk,gk->gyx", d, q) * inv
        t = np.einsum("gk,gk->g", e2, q)[:, None, None] * inv
    hit = (inside & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0)
           & (t > t_range[0]) & (t < t_range[1]))
    g, j, i = np.nonzero(hit)
    if not len(g):
        return
    pixel = ys[g, j] * ws + xs[g, i]
    tt = t[g, j, i]
    np.minimum.at(best_t, pixel, tt)
    winner = tt == best_t[pixel]
    best_index[pixel[winner]] = group[g[winner]]
