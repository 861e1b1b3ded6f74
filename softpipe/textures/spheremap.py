"""Sphere maps, the lecture's section 1c, and GL_SPHERE_MAP texture generation.

The same map written two ways, for a reflection vector r in sphere-map (eye) space:

- GL's (GL 2.1 section 2.11.4, eq. 2.5): ``m = 2 sqrt(r_x^2 + r_y^2 + (r_z + 1)^2)``,
  ``s = r_x / m + 1/2``, ``t = r_y / m + 1/2`` (:func:`sphere_map_coords`);
- the lecture's: the mirror sphere's normal lies half-way between r and the eye
  direction (0, 0, 1), ``n = (r_x, r_y, r_z + 1) / m'`` with ``m' = m / 2``, and
  n's x and y give ``(u, v) = (n_x / 2 + 1/2, n_y / 2 + 1/2)``
  (:func:`sphere_map_normal`), which is GL's s, t since ``n_x / 2 = r_x / m``.

r is normalized first (GL's r is a unit vector by construction), by its largest
component, so 1e-30 and 1e30 components work. The singular direction r = (0, 0, -1)
(m = 0: the sphere's rim, every rim point at once) maps to (s, t) = (1, 1/2), the limit
of r = (e, 0, -1) as e -> 0+; directions near it are computed as they are (finite).
The zero vector and NaN are treated as r = (0, 0, 1), the map's centre.
"""

from __future__ import annotations

import math

from numba import njit

from .sampling import sample_face, unit_direction


@njit(cache=True, error_model="numpy")
def sphere_map_normal(rx, ry, rz):
    """The lecture's mirror-sphere normal ``n = (r_x, r_y, r_z + 1) / m'`` for the unit
    r, ``m' = sqrt(r_x^2 + r_y^2 + (r_z + 1)^2)``; (1, 0, 0) at r = (0, 0, -1)."""
    x, y, z = unit_direction(rx, ry, rz)
    half = math.sqrt(x * x + y * y + (z + 1.0) * (z + 1.0))
    if half == 0.0:
        return 1.0, 0.0, 0.0
    return x / half, y / half, (z + 1.0) / half


@njit(cache=True, error_model="numpy")
def sphere_map_coords(rx, ry, rz):
    """GL_SPHERE_MAP's ``(s, t)`` of r (module docstring); (1, 1/2) at r = (0, 0, -1)."""
    x, y, z = unit_direction(rx, ry, rz)
    m = 2.0 * math.sqrt(x * x + y * y + (z + 1.0) * (z + 1.0))
    if m == 0.0:
        return 1.0, 0.5
    return x / m + 0.5, y / m + 0.5


@njit(cache=True, inline='always', error_model="numpy")
def texture_sphere_map(sampler, rx, ry, rz):
    """The sphere map's colour along r: level 0 at :func:`sphere_map_coords` with the
    magnification filter (lambda 0).

    Parameters
    ----------
    sampler : (texels (T, 4) float32, levels (L, 3) int64, params (6,) int64)
        The :meth:`~softpipe.textures.Texture2D.sampler` tuple of a sphere map.
    rx, ry, rz : float
        The direction in the sphere map's (eye) space, any length.

    Returns
    -------
    (r, g, b, a) : tuple of 4 floats
    """
    s, t = sphere_map_coords(rx, ry, rz)
    return sample_face(sampler, 0, s, t, 0.0)
