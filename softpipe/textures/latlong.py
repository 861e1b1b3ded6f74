"""Lat-long (Blinn & Newell) environment maps, the lecture's section 1a.

A direction r (normalized first) has latitude ``rho = arccos(-r_z)`` in [0, pi] and
longitude ``phi = atan2(r_y, r_x)`` (atan2, so r_x = 0 is legal); the texture
coordinates are ``u = phi / (2 pi)`` taken into [0, 1) and ``v = rho / pi`` in [0, 1]:
u = 0 is +X (phi = 0, the seam), u = 1/4 is +Y; v = 0 is -Z (row 0 of the image), v = 1
is +Z. Sample with a texture that wraps in u and clamps in v
(:func:`softpipe.textures.latlong_texture`).
"""

from __future__ import annotations

import math

from numba import njit

from .sampling import sample_face, unit_direction


@njit(cache=True, error_model="numpy")
def latlong_coords(rx, ry, rz):
    """``(u, v)`` of direction r (module docstring). The arccos argument is clamped to
    [-1, 1]; r is normalized first (``unit_direction``:
    1e-30 and 1e30 components work); the zero vector (and a NaN direction) is treated
    as +Z, as cube maps do: (u, v) = (0, 1)."""
    x, y, z = unit_direction(rx, ry, rz)
    rho = math.acos(min(max(-z, -1.0), 1.0))
    u = math.atan2(y, x) / (2.0 * math.pi)
    if u < 0.0:
        u += 1.0
    if u >= 1.0:                   # -tiny + 1 rounds to 1
        u = 0.0
    return u, rho / math.pi


@njit(cache=True, inline='always', error_model="numpy")
def texture_latlong(sampler, rx, ry, rz):
    """The lat-long map's colour along r: level 0 at :func:`latlong_coords` with the
    magnification filter (lambda 0).

    Parameters
    ----------
    sampler : (texels (T, 4) float32, levels (L, 3) int64, params (6,) int64)
        The :meth:`~softpipe.textures.Texture2D.sampler` tuple of a lat-long map
        (:func:`softpipe.textures.latlong_texture`).
    rx, ry, rz : float
        The direction, any length.

    Returns
    -------
    (r, g, b, a) : tuple of 4 floats
    """
    u, v = latlong_coords(rx, ry, rz)
    return sample_face(sampler, 0, u, v, 0.0)
