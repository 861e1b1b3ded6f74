"""Normal maps for bump mapping, the lecture's section 2, stored the way C8E2f_bumpSurf
reads them: a unit tangent-space normal n as ``(n + 1) / 2`` in RGB (alpha 1), decoded by
``expand(v) = 2 v - 1``.

Tangent space: u along +s (texture x), v along +t, the geometric normal along +z, so a
flat map holds (0.5, 0.5, 1) and decodes to (0, 0, 1) exactly.

- :func:`normal_map_from_offsets`: variant 1, signed (b_u, b_v) scale the two vectors
  perpendicular to the normal: ``n' = n + b_u u + b_v v = (b_u, b_v, 1)``, normalized.
- :func:`normal_map_from_height`: variant 2, a height field h: the difference of
  neighbouring columns is the u slope, of neighbouring rows the v slope,
  ``d_u = h[j, i+1] - h[j, i]``, ``d_v = h[j+1, i] - h[j, i]``; the surface z = scale h
  has the normal ``(-scale d_u, -scale d_v, 1)``, normalized (so b_u = -scale d_u).
  The differences wrap around at the last column and row, as a REPEAT texture tiles.

Normalization divides by the largest component first, so slopes of 1e4 and more stay
finite: the normal then lies almost in the tangent plane, as it should; a slope that
overflows float64 (height steps near 1e308) is taken as the largest float, so its normal
lies in the tangent plane.
"""

from __future__ import annotations

import numpy as np

from ..constants import LINEAR, REPEAT
from ..validation import finite_scalar, float_array
from .texture import Texture2D


def _encoded(bu: np.ndarray, bv: np.ndarray, **texture_options) -> Texture2D:
    """The normal map of n = normalize(b_u, b_v, 1), scaled by its largest component."""
    vectors = np.stack([bu, bv, np.ones_like(bu)], axis=-1)
    vectors /= np.max(np.abs(vectors), axis=-1, keepdims=True)
    vectors /= np.linalg.norm(vectors, axis=-1, keepdims=True)
    rgba = np.ones(bu.shape + (4,), dtype=np.float32)
    rgba[..., :3] = (vectors + 1.0) * 0.5
    options = {"wrap_s": REPEAT, "wrap_t": REPEAT, "min_filter": LINEAR, "mag_filter": LINEAR}
    options.update(texture_options)
    return Texture2D(rgba, **options)


def normal_map_from_offsets(bu, bv, **texture_options) -> Texture2D:
    """Variant 1: signed offsets ``bu``, ``bv`` -> the map of normalize(b_u, b_v, 1).

    Parameters
    ----------
    bu, bv : (H, W) float arrays
        The offsets along u (+s) and v (+t) per texel, row 0 at t = 0.
    **texture_options
        Passed to :class:`Texture2D` (default REPEAT, LINEAR).

    Returns
    -------
    Texture2D
        (H, W, 4) float32 texels: ``(n + 1) / 2`` in RGB, alpha 1.
    """
    bu = float_array("bu", bu, (None, None)).astype(np.float64)
    bv = float_array("bv", bv, bu.shape).astype(np.float64)
    return _encoded(bu, bv, **texture_options)


def normal_map_from_height(height, scale: float = 1.0, **texture_options) -> Texture2D:
    """Variant 2: a height field -> its normal map by the column and row differences
    (module docstring).

    Parameters
    ----------
    height : (H, W) float array
        The height h per texel, row 0 at t = 0.
    scale : float
        The height of one unit of h, in texels.
    **texture_options
        Passed to :class:`Texture2D` (default REPEAT, LINEAR).

    Returns
    -------
    Texture2D
        (H, W, 4) float32 texels: ``(n + 1) / 2`` in RGB, alpha 1.
    """
    height = float_array("height", height, (None, None)).astype(np.float64)
    scale = finite_scalar("scale", scale)
    with np.errstate(over="ignore", invalid="ignore"):
        d_u = np.roll(height, -1, axis=1) - height
        d_v = np.roll(height, -1, axis=0) - height
        b_u, b_v = -scale * d_u, -scale * d_v
    # A slope beyond float64 (a step of 2e308, or a huge scale) is a vertical step: its
    # normal lies in the tangent plane, the limit of large finite slopes (not NaN);
    # scale 0 times an overflowed step is flat.
    big = np.finfo(np.float64).max
    b_u = np.nan_to_num(b_u, nan=0.0, posinf=big, neginf=-big)
    b_v = np.nan_to_num(b_v, nan=0.0, posinf=big, neginf=-big)
    return _encoded(b_u, b_v, **texture_options)
