"""Texel selection and filtering, GL 4.6 sections 8.14 (minification) and 8.15
(magnification), as Numba functions that fragment programs call per fragment.

A **sampler** is the tuple ``(texels, levels, params)`` that :meth:`Texture2D.sampler`
and :meth:`CubeMap.sampler` return (views of the texture's one store, never copies):

- ``texels`` : (T, 4) float32, every level's texels, RGBA, packed one after another;
- ``levels`` : (L, 3) int64, per mip level ``(offset, height, width)``: the texel (i, j)
  of face f (0 for a 2D texture) of level k is ``texels[offset + (f h + j) w + i]``,
  row j at t = (j + 0.5) / h, so row 0 is t = 0 (the first row given to glTexImage2D);
- ``params`` : (6,) int64, ``(wrap_s, wrap_t, min_filter, mag_filter, seamless,
  lod_bias)``, the first four as GL enums, ``seamless`` 1 for a cube map with
  GL_TEXTURE_CUBE_MAP_SEAMLESS (8.13.1), else 0, ``lod_bias`` GL_TEXTURE_LOD_BIAS in
  units of :data:`LOD_BIAS_UNIT` (fixed point: the tuple stays all int64, and
  ``n * 2^-32`` is exact in float64).

2D textures and cube maps share the type, so one compiled fragment loop serves both.

The rules (``u = s w``, ``v = t h``):

- NEAREST: ``i = wrap(floor(u))`` (8.14.2, eq. 8.19); LINEAR: ``i0 = wrap(floor(u - 1/2))``,
  ``i1 = wrap(i0 + 1)``, ``alpha = frac(u - 1/2)``, likewise j, beta, and
  ``tau = (1-alpha)(1-beta) t00 + alpha (1-beta) t10 + (1-alpha) beta t01 + alpha beta t11``.
- wrap (table 8.20): REPEAT ``i mod size``; CLAMP_TO_EDGE ``clamp(i, 0, size-1)``;
  MIRRORED_REPEAT ``(size-1) - mirror((i mod 2 size) - size)``.
- lambda (8.14.1): ``lambda_base + lod_bias``, ``lambda_base = log2(rho)``,
  ``rho = max(|d(u, v)/dx|, |d(u, v)/dy|)`` at level 0, or the ``lod`` of textureLod
  (which the texture's bias is added to as well: GLSL's textureLod gives lambda_base);
  the bias is the texture object's only (no shader bias), within
  +-MAX_TEXTURE_LOD_BIAS by construction, so GL's clamp of the bias is a no-op;
  magnification when ``lambda <= c`` with ``c = 1/2`` for a LINEAR magnification filter
  and a NEAREST_MIPMAP_* minification filter, else ``c = 0`` (8.15);
  ``*_MIPMAP_NEAREST``: level ``d = ceil(lambda + 1/2) - 1`` (0 for lambda <= 1/2);
  ``*_MIPMAP_LINEAR``: levels ``floor(lambda)`` and one above, blended by
  ``frac(lambda)``; both clamped to the last level q (8.14.3).

What GL leaves open, decided here so that no index is ever out of bounds (Numba does
no bounds checks):

- a NaN coordinate is 0 (for REPEAT and CLAMP_TO_EDGE: texel 0's edge); +-inf and
  huge coordinates are wrapped in float64 before scaling (REPEAT: ``s - floor(s)``,
  exact; ``s = 1e30`` is t = 0, as in exact arithmetic), and clamped to [-1, 2]
  for CLAMP_TO_EDGE, which changes no texel choice;
- a NaN lambda is magnification (level 0); lambda is clamped to GL's default
  [MIN_LOD, MAX_LOD] = [-1000, 1000];
- every index is finally clamped into its level, whatever the arithmetic did.

The public lookups (``texture_2d``, ``texture_cube``, their ``_lod`` forms) and the path
from a level choice to one level's filtered colour are inlined into their caller
(``inline='always'``): a call that passes a sampler on costs per fragment the passing of
its three arrays and their reference counts. A blend of two mip levels and seamless cube
filtering stay one call (:func:`blend_levels`), so each lookup inlines one level's
filter. Measured on one thread, 490k coherent bilinear lookups, together with the loop's
borrowed samplers (:mod:`~softpipe.textures.borrowed`): ``texture_2d`` 55 -> 21 ns,
``texture_cube`` 87 -> 24 ns. The texel read itself stays a function of its own (LLVM
inlines it; inlining it in Numba measured no faster and compiled 3 s longer). Every
function here is compiled with ``error_model="numpy"``: no path can raise (none needs
to), and a raise path keeps Numba from pruning reference counting. ``texture_2d``
computes lambda only when the minification and magnification filters differ: with one
filter for both, lambda cannot change the result.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..cg import normalize
from ..constants import (
    LINEAR,
    LINEAR_MIPMAP_LINEAR,
    LINEAR_MIPMAP_NEAREST,
    MIRRORED_REPEAT,
    NEAREST,
    NEAREST_MIPMAP_LINEAR,
    NEAREST_MIPMAP_NEAREST,
    REPEAT,
)

WRAP_S, WRAP_T, MIN_FILTER, MAG_FILTER, SEAMLESS, LOD_BIAS = range(6)
"""Positions in a sampler's ``params``."""

LOD_BIAS_UNIT = 2.0 ** -32
"""The fixed-point unit of ``params[LOD_BIAS]``: the bias is ``params[LOD_BIAS] * 2^-32``."""

_HUGE = 1e300
_MAX_LOD = 1000.0


@njit(cache=True, error_model="numpy")
def wrap_coordinate(s, mode):
    """A finite texture coordinate with the same texels as ``s`` under ``mode``:
    NaN -> 0; REPEAT to [0, 1), MIRRORED_REPEAT to [0, 2) (their periods, exactly in
    float64), CLAMP_TO_EDGE to [-1, 2]."""
    if s != s:
        return 0.0
    s = min(max(s, -_HUGE), _HUGE)
    if mode == REPEAT:
        return s - np.floor(s)
    if mode == MIRRORED_REPEAT:
        return s - 2.0 * np.floor(0.5 * s)
    return min(max(s, -1.0), 2.0)


@njit(cache=True, error_model="numpy")
def wrap_index(i, size, mode):
    """GL 4.6 table 8.20's wrap(i) of an integer texel index, then clamped into
    [0, size - 1] (a no-op for exact arithmetic; the bounds guarantee)."""
    if 0 <= i < size:                  # every mode's wrap is i itself: no division
        return i
    if mode == REPEAT:
        i = i % size
    elif mode == MIRRORED_REPEAT:
        i = i % (2 * size)
        if i >= size:
            i = 2 * size - 1 - i
    return min(max(i, 0), size - 1)


@njit(cache=True, error_model="numpy")
def texel(texels, base, width, i, j):
    """The RGBA texel (i, j) of the face image starting at ``texels[base]``; the index
    is kept inside the store, so a 2D sampler given to a cube lookup (faces 1-5) still
    reads texels of its own."""
    k = min(max(base + j * width + i, 0), texels.shape[0] - 1)
    return (float(texels[k, 0]), float(texels[k, 1]), float(texels[k, 2]),
            float(texels[k, 3]))


@njit(cache=True, error_model="numpy")
def linear_footprint(s, t, width, height):
    """LINEAR's lower-left texel (i0, j0) and weights (alpha, beta): u = s w - 1/2."""
    u = s * width - 0.5
    v = t * height - 0.5
    fu = np.floor(u)
    fv = np.floor(v)
    return int(fu), int(fv), u - fu, v - fv


@njit(cache=True, error_model="numpy")
def mix(c0, c1, f):
    """(1 - f) c0 + f c1 per channel, evaluated as c0 + f (c1 - c0) (as llvmpipe's lerp):
    equal texels give themselves exactly, which the weighted sum, whose weights round to a
    sum of 1 +- 1 ulp, does not (a flat normal map must decode to (0, 0, 1) exactly).
    LINEAR_MIPMAP_* between two levels (eq. 8.23)."""
    return (c0[0] + f * (c1[0] - c0[0]), c0[1] + f * (c1[1] - c0[1]),
            c0[2] + f * (c1[2] - c0[2]), c0[3] + f * (c1[3] - c0[3]))


@njit(cache=True, error_model="numpy")
def bilinear(c00, c10, c01, c11, alpha, beta):
    """GL's LINEAR weighting of four texels (eq. 8.22), as two lerps along s and one
    along t (:func:`mix`; the same value in exact arithmetic, and exact for equal
    texels)."""
    return mix(mix(c00, c10, alpha), mix(c01, c11, alpha), beta)


@njit(cache=True, inline='always', error_model="numpy")
def sample_level(sampler, face, level, s, t, linear):
    """NEAREST (``linear=False``) or LINEAR filtering of one face of one level, with the
    sampler's wrap modes (a 2D texture has the one face 0)."""
    texels, levels, params = sampler
    height, width = levels[level, 1], levels[level, 2]
    base = levels[level, 0] + face * height * width
    wrap_s, wrap_t = params[WRAP_S], params[WRAP_T]
    s = wrap_coordinate(s, wrap_s)
    t = wrap_coordinate(t, wrap_t)
    if not linear:
        i = wrap_index(int(np.floor(s * width)), width, wrap_s)
        j = wrap_index(int(np.floor(t * height)), height, wrap_t)
        return texel(texels, base, width, i, j)
    i0, j0, alpha, beta = linear_footprint(s, t, width, height)
    i1 = wrap_index(i0 + 1, width, wrap_s)
    j1 = wrap_index(j0 + 1, height, wrap_t)
    i0 = wrap_index(i0, width, wrap_s)
    j0 = wrap_index(j0, height, wrap_t)
    return bilinear(texel(texels, base, width, i0, j0), texel(texels, base, width, i1, j0),
                    texel(texels, base, width, i0, j1), texel(texels, base, width, i1, j1),
                    alpha, beta)


@njit(cache=True, inline='always', error_model="numpy")
def level_choice(params, n_levels, lod):
    """GL 4.6 8.14-8.15: which levels a lambda uses and how, as
    ``(level0, level1, fraction, linear)``: the result is
    ``(1 - fraction) tau(level0) + fraction tau(level1)``, each level filtered LINEAR
    when ``linear`` (else NEAREST)."""
    min_filter, mag_filter = params[MIN_FILTER], params[MAG_FILTER]
    c = 0.0
    if mag_filter == LINEAR and (min_filter == NEAREST_MIPMAP_NEAREST
                                 or min_filter == NEAREST_MIPMAP_LINEAR):
        c = 0.5
    if not lod > c:                               # magnification; also a NaN lambda
        return 0, 0, 0.0, mag_filter == LINEAR
    if min_filter == NEAREST or min_filter == LINEAR:
        return 0, 0, 0.0, min_filter == LINEAR
    linear = min_filter == LINEAR_MIPMAP_NEAREST or min_filter == LINEAR_MIPMAP_LINEAR
    q = n_levels - 1
    lod = min(lod, _MAX_LOD)
    if min_filter == NEAREST_MIPMAP_NEAREST or min_filter == LINEAR_MIPMAP_NEAREST:
        if lod <= 0.5:
            return 0, 0, 0.0, linear
        if lod > q + 0.5:
            return q, q, 0.0, linear
        d = int(np.ceil(lod + 0.5)) - 1
        return d, d, 0.0, linear
    if lod >= q:
        return q, q, 0.0, linear
    d = int(np.floor(lod))
    return d, d + 1, lod - d, linear


@njit(cache=True, inline='always', error_model="numpy")
def sample_face(sampler, face, s, t, lod):
    """Filter one face of a sampler at lambda_base ``lod`` plus the texture's
    GL_TEXTURE_LOD_BIAS (GL 4.6 eq. 8.6, 8.14-8.15). The common case, one level filtered
    without crossing faces, is inlined into the caller; a blend of two levels and
    seamless cube filtering are a call to :func:`blend_levels`."""
    params = sampler[2]
    lod = lod + params[LOD_BIAS] * LOD_BIAS_UNIT
    level0, level1, fraction, linear = level_choice(params, sampler[1].shape[0], lod)
    if fraction == 0.0 and not (linear and sampler[2][SEAMLESS]):
        return sample_level(sampler, face, level0, s, t, linear)
    return blend_levels(sampler, face, level0, level1, fraction, s, t, linear)


@njit(cache=True, error_model="numpy")
def blend_levels(sampler, face, level0, level1, fraction, s, t, linear):
    """``(1 - fraction) tau(level0) + fraction tau(level1)`` (eq. 8.23; level0 alone for
    ``fraction = 0``), each level by :func:`filter_level`."""
    c0 = filter_level(sampler, face, level0, s, t, linear)
    if fraction == 0.0:
        return c0
    return mix(c0, filter_level(sampler, face, level1, s, t, linear), fraction)


@njit(cache=True, inline='always', error_model="numpy")
def filter_level(sampler, face, level, s, t, linear):
    """One level's NEAREST or LINEAR result; LINEAR across cube faces when seamless."""
    if linear and sampler[2][SEAMLESS]:
        return seamless_linear(sampler, face, level, s, t)
    return sample_level(sampler, face, level, s, t, linear)


@njit(cache=True, error_model="numpy")
def scale_factor(s_dx, t_dx, s_dy, t_dy, width, height):
    """lambda = log2(rho), rho = max(|d(s w, t h)/dx|, |d(s w, t h)/dy|) (GL 4.6 eq. 8.7,
    the exact lengths, not the allowed max-of-components approximation); -inf for zero
    derivatives (magnification)."""
    rho_x = math.hypot(s_dx * width, t_dx * height)
    rho_y = math.hypot(s_dy * width, t_dy * height)
    rho = max(rho_x, rho_y)
    if rho == 0.0:
        return -math.inf
    return math.log2(rho)


@njit(cache=True, inline='always', error_model="numpy")
def texture_2d(sampler, s, t, s_dx, t_dx, s_dy, t_dy):
    """GLSL ``texture(sampler2D, vec2(s, t))`` given the coordinates' screen-space
    derivatives (a fragment program's ``uv_dx``, ``uv_dy``): lambda_base from them at
    level 0, plus the texture's ``lod_bias``, then GL's magnification/minification
    rules.

    Parameters
    ----------
    sampler : (texels (T, 4) float32, levels (L, 3) int64, params (6,) int64)
        A texture's :meth:`~softpipe.textures.Texture2D.sampler` tuple (module docstring).
    s, t : float
        Texture coordinates (any value: NaN and inf are defined, module docstring).
    s_dx, t_dx, s_dy, t_dy : float
        d(s, t)/dx and d(s, t)/dy in window pixels.

    Returns
    -------
    (r, g, b, a) : tuple of 4 floats
    """
    levels, params = sampler[1], sampler[2]
    if params[MIN_FILTER] == params[MAG_FILTER]:     # one filter at any lambda: none needed
        return sample_face(sampler, 0, s, t, 0.0)
    lod = scale_factor(s_dx, t_dx, s_dy, t_dy, levels[0, 2], levels[0, 1])
    return sample_face(sampler, 0, s, t, lod)


@njit(cache=True, inline='always', error_model="numpy")
def texture_2d_lod(sampler, s, t, lod):
    """GLSL ``textureLod(sampler2D, vec2(s, t), lod)``: lambda given.

    Parameters
    ----------
    sampler : (texels (T, 4) float32, levels (L, 3) int64, params (6,) int64)
        A texture's :meth:`~softpipe.textures.Texture2D.sampler` tuple (module docstring).
    s, t : float
        Texture coordinates.
    lod : float
        lambda_base (the texture's ``lod_bias`` is added); lambda at or below the
        switch-over c (module docstring), or NaN, magnifies level 0.

    Returns
    -------
    (r, g, b, a) : tuple of 4 floats
    """
    return sample_face(sampler, 0, s, t, lod)



@njit(cache=True, error_model="numpy")
def unit_direction(rx, ry, rz):
    """r / |r| by :func:`softpipe.cg.normalize` (no overflow or underflow; an
    infinite component counts as +-1, the others as 0); (0, 0, 1) for the zero vector
    or a NaN component."""
    x, y, z = normalize((rx, ry, rz))
    if x == 0.0 and y == 0.0 and z == 0.0:
        return 0.0, 0.0, 1.0
    return x, y, z


# -- cube maps (GL 4.6 section 8.13) -----------------------------------------------------

@njit(cache=True, error_model="numpy")
def cube_face(rx, ry, rz):
    """GL 4.6 table 8.19 ("Selection of cube map images"): ``(face, s, t)`` of direction r,
    faces numbered 0..5 for +X, -X, +Y, -Y, +Z, -Z, ``s = (sc / |ma| + 1) / 2``,
    ``t = (tc / |ma| + 1) / 2``.

    Ties, which GL leaves open, are llvmpipe's (measured): X is major only when
    ``|rx| > |ry|`` and ``|rx| > |rz|``, else Y when ``|ry| > |rz|``, else Z; so Z wins
    over X and Y, Y over X, and a NaN component gives Z. The sign picks the positive face
    unless the component is < 0 (so +Z for rz = 0). The zero vector is +Z's centre
    (s = t = 1/2), as llvmpipe; the inputs need not be normalized, and 1e-30 or 1e30
    components give the same face and coordinates as their unit vector.
    """
    ax, ay, az = abs(rx), abs(ry), abs(rz)
    if ax > ay and ax > az:
        if rx < 0.0:
            face, sc, tc = 1, rz, -ry
        else:
            face, sc, tc = 0, -rz, -ry
        ma = ax
    elif ay > az:
        if ry < 0.0:
            face, sc, tc = 3, rx, -rz
        else:
            face, sc, tc = 2, rx, rz
        ma = ay
    else:
        if rz < 0.0:
            face, sc, tc = 5, -rx, -ry
        else:
            face, sc, tc = 4, rx, -ry
        ma = az
    if ma == 0.0:                      # the zero vector (NaN components stay NaN)
        return face, 0.5 + 0.0 * sc, 0.5 + 0.0 * tc
    return face, 0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0)


@njit(cache=True, error_model="numpy")
def cube_direction(face, s, t):
    """The inverse of :func:`cube_face`: the direction (on the cube ``|r|_inf = 1``) that
    face ``face`` (0..5: +X, -X, +Y, -Y, +Z, -Z) shows at (s, t)."""
    sc = 2.0 * s - 1.0
    tc = 2.0 * t - 1.0
    if face == 0:
        return 1.0, -tc, -sc
    if face == 1:
        return -1.0, -tc, sc
    if face == 2:
        return sc, 1.0, tc
    if face == 3:
        return sc, -1.0, -tc
    if face == 4:
        return sc, -tc, 1.0
    return -sc, -tc, -1.0


@njit(cache=True, error_model="numpy")
def _cube_texel(texels, base, size, face, i, j):
    """Texel (i, j) of a face, where i or j may be one step outside it: that texel is
    then the adjacent face's texel across the edge (GL 4.6 8.13.1), found by looking up
    the direction of the outside texel's centre (it falls inside the adjacent texel)."""
    if 0 <= i < size and 0 <= j < size:
        return texel(texels, base + face * size * size, size, i, j)
    rx, ry, rz = cube_direction(face, (i + 0.5) / size, (j + 0.5) / size)
    other, s, t = cube_face(rx, ry, rz)
    i = min(max(int(np.floor(s * size)), 0), size - 1)
    j = min(max(int(np.floor(t * size)), 0), size - 1)
    return texel(texels, base + other * size * size, size, i, j)


@njit(cache=True, error_model="numpy")
def seamless_linear(sampler, face, level, s, t):
    """LINEAR filtering of a cube map level with GL_TEXTURE_CUBE_MAP_SEAMLESS (GL 4.6
    8.13.1): texels of the 2x2 footprint beyond an edge come from the adjacent face. At
    a cube corner the footprint texel outside on both axes has no face; GL leaves it to
    the implementation, softpipe uses the mean of the three others (as llvmpipe)."""
    texels, levels, _ = sampler
    base, size = levels[level, 0], levels[level, 2]
    s = min(max(s, 0.0), 1.0) if s == s else 0.0
    t = min(max(t, 0.0), 1.0) if t == t else 0.0
    i0, j0, alpha, beta = linear_footprint(s, t, size, size)
    i1, j1 = i0 + 1, j0 + 1
    c00 = _cube_texel(texels, base, size, face, i0, j0)
    c10 = _cube_texel(texels, base, size, face, i1, j0)
    c01 = _cube_texel(texels, base, size, face, i0, j1)
    c11 = _cube_texel(texels, base, size, face, i1, j1)
    out_i0, out_i1 = i0 < 0, i1 >= size
    out_j0, out_j1 = j0 < 0, j1 >= size
    third = 1.0 / 3.0
    if out_i0 and out_j0:
        c00 = mix(mix(c10, c01, 0.5), c11, third)
    elif out_i1 and out_j0:
        c10 = mix(mix(c00, c11, 0.5), c01, third)
    elif out_i0 and out_j1:
        c01 = mix(mix(c00, c11, 0.5), c10, third)
    elif out_i1 and out_j1:
        c11 = mix(mix(c10, c01, 0.5), c00, third)
    return bilinear(c00, c10, c01, c11, alpha, beta)


@njit(cache=True, inline='always', error_model="numpy")
def texture_cube_lod(sampler, rx, ry, rz, lod):
    """GLSL ``textureLod(samplerCube, r, lod)``: the face and (s, t) by
    :func:`cube_face`, then that face filtered at lambda ``lod``.

    Parameters
    ----------
    sampler : (texels (T, 4) float32, levels (L, 3) int64, params (6,) int64)
        A :meth:`~softpipe.textures.CubeMap.sampler` tuple.
    rx, ry, rz : float
        The direction, any length (the zero vector reads +Z's centre).
    lod : float
        lambda_base (the texture's ``lod_bias`` is added).

    Returns
    -------
    (r, g, b, a) : tuple of 4 floats
    """
    face, s, t = cube_face(rx, ry, rz)
    return sample_face(sampler, face, s, t, lod)


@njit(cache=True, inline='always', error_model="numpy")
def texture_cube(sampler, rx, ry, rz):
    """GLSL ``textureLod(samplerCube, r, 0.0)``: level 0 with the magnification filter
    (lambda = 0, or the texture's ``lod_bias`` where it has one), the lookup of the
    lecture's texCUBE.

    Parameters
    ----------
    sampler : (texels (T, 4) float32, levels (L, 3) int64, params (6,) int64)
        A :meth:`~softpipe.textures.CubeMap.sampler` tuple.
    rx, ry, rz : float
        The direction, any length (the zero vector reads +Z's centre).

    Returns
    -------
    (r, g, b, a) : tuple of 4 floats
    """
    return texture_cube_lod(sampler, rx, ry, rz, 0.0)
