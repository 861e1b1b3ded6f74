"""2D textures: one float32 RGBA store per texture, its mip chain, and the sampler tuple
fragment programs receive (GL 4.6 chapter 8; GL 2.1 section 3.8).

Conventions, shared with the GL twin (which uploads the same arrays to glTexImage2D):

- **Rows.** Row 0 of the image is t = 0, the first row glTexImage2D is given. An image
  read from a file (imageio: top row first) therefore has its top row at t = 0, i.e.
  it appears flipped vertically relative to GL's usual "t = 0 at the bottom of the
  picture"; pass ``image[::-1]`` for that. softpipe never flips for you.
- **Channels.** An (H, W) image is one channel. 1, 2, 3 channels expand as GL's RED, RG,
  RGB formats do: (r, 0, 0, 1), (r, g, 0, 1), (r, g, b, 1); 4 channels are RGBA.
- **Values.** Unsigned integer texels are divided by 2^b - 1, as GL reads its UNORM
  formats (uint8 / 255, uint16 / 65535); float ones are kept (stored as float32, a
  GL_RGBA32F texture). NaN or infinite texels are rejected.
- **Size.** At most :data:`MAX_TEXTURE_SIZE` texels on a side.
- **Mip levels** exist only for a mipmapped minification filter, built on first use:
  sizes ``max(1, floor(w / 2))`` x ``max(1, floor(h / 2))`` down to 1 x 1
  (non-power-of-two allowed, GL 4.6 8.14.3), each texel the mean of the 2x2 block
  (2i, 2j)..(2i + 1, 2j + 1) of the level above (a one-texel side repeats its texel;
  an odd side's last row or column is dropped, as a box filter of floor size does).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from ..constants import (
    CLAMP_TO_EDGE,
    LINEAR,
    MAG_FILTERS,
    MIN_FILTERS,
    NEAREST,
    REPEAT,
    WRAP_MODES,
)
from ..validation import enum, finite_scalar, real_array
from .sampling import LOD_BIAS, LOD_BIAS_UNIT, cube_face, sample_face

MIPMAPPED = tuple(f for f in MIN_FILTERS if f not in (NEAREST, LINEAR))
"""The minification filters that read mip levels."""

MAX_TEXTURE_SIZE = 16384
"""GL_MAX_TEXTURE_SIZE (and GL_MAX_CUBE_MAP_TEXTURE_SIZE): the largest side of a
texture, as of the framebuffer (a 16384 x 16384 RGBA float32 level is 4 GiB)."""

MAX_TEXTURE_LOD_BIAS = 16.0
"""GL_MAX_TEXTURE_LOD_BIAS: the largest |lod_bias| a texture takes. GL requires at least
2.0; 16 is llvmpipe's (Mesa 22.3), so the GL twin applies any bias softpipe takes
unclamped."""


def lod_bias_units(value) -> int:
    """GL_TEXTURE_LOD_BIAS ``value``, checked (a finite real, |value| <=
    :data:`MAX_TEXTURE_LOD_BIAS`), as the nearest whole number of
    :data:`~softpipe.textures.sampling.LOD_BIAS_UNIT` (2^-32): the sampler's fixed point."""
    bias = finite_scalar("lod_bias", value)
    if abs(bias) > MAX_TEXTURE_LOD_BIAS:
        raise ValueError(f"lod_bias: must be within +-{MAX_TEXTURE_LOD_BIAS:g} "
                         f"(MAX_TEXTURE_LOD_BIAS), got {bias}")
    return round(bias / LOD_BIAS_UNIT)


def texel_image(name: str, image, faces: bool = False) -> np.ndarray:
    """``image`` as (H, W, 4) float32 RGBA (or (F, H, W, 4) with ``faces``): unsigned
    integers / (2^b - 1) or float, channels expanded as GL's RED/RG/RGB; errors name
    ``name``. Integers are divided straight into the new store, in float32, so the only
    memory used besides ``image`` is the store itself."""
    try:
        array = np.asarray(image)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected an image array, got {type(image).__name__}") from None
    unsigned = np.issubdtype(array.dtype, np.unsignedinteger)
    if not (unsigned or np.issubdtype(array.dtype, np.floating)):
        raise TypeError(f"{name}: expected unsigned integer or float texels, "
                        f"got dtype {array.dtype}")
    lead = 1 if faces else 0
    if array.ndim == 2 + lead:
        array = array[..., None]
    if array.ndim != 3 + lead or not 1 <= array.shape[-1] <= 4:
        raise ValueError(f"{name}: expected shape {'(6, N, N' if faces else '(H, W'}) or "
                         f"{'(6, N, N' if faces else '(H, W'}, 1..4), got {array.shape}")
    if array.size == 0:
        raise ValueError(f"{name}: the image is empty (shape {array.shape})")
    height, width = array.shape[lead:lead + 2]
    if max(height, width) > MAX_TEXTURE_SIZE:
        raise ValueError(f"{name}: a texture is at most {MAX_TEXTURE_SIZE} texels on a side "
                         f"(MAX_TEXTURE_SIZE), got {width}x{height}")
    texels = np.empty((*array.shape[:-1], 4), dtype=np.float32)
    channels = array.shape[-1]
    if unsigned:                                     # GL's UNORM: 2^b - 1 is 1.0
        np.divide(array, np.float32(np.iinfo(array.dtype).max), out=texels[..., :channels],
                  dtype=np.float32)
    else:
        with np.errstate(over="ignore"):
            texels[..., :channels] = array
        if not np.all(np.isfinite(texels[..., :channels])):
            raise ValueError(f"{name}: contains NaN or infinite texels (or beyond float32)")
    texels[..., channels:3] = 0.0
    if channels < 4:
        texels[..., 3] = 1.0
    return texels


def mip_chain(base: np.ndarray) -> list[np.ndarray]:
    """Levels 0..q of a (F, H, W, 4) image stack by 2x2 box filtering (module docstring)."""
    levels = [base]
    while levels[-1].shape[1] > 1 or levels[-1].shape[2] > 1:
        above = levels[-1].astype(np.float64)
        rows = _pairs(above, 1)
        total = sum(cols for row in rows for cols in _pairs(row, 2))
        # a sum of four arrays, never the 0 of an empty sum that mypy allows for
        levels.append((total / 4.0).astype(np.float32))  # type: ignore[union-attr]
    return levels


def _pairs(image: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """The even and odd lines along ``axis`` (of floor(n / 2) each), or the one line
    twice where n = 1."""
    n = image.shape[axis]
    if n == 1:
        return image, image
    half = n // 2
    take = [slice(None)] * image.ndim
    take[axis] = slice(0, 2 * half, 2)
    even = image[tuple(take)]
    take[axis] = slice(1, 2 * half, 2)
    return even, image[tuple(take)]


def pack_levels(levels: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """One (T, 4) float32 store for all levels, the (L, 3) ``(offset, h, w)`` table and
    each level as a view of the store. A single level is not copied."""
    if len(levels) == 1 and levels[0].flags.c_contiguous:
        store = levels[0].reshape(-1, 4)
    else:
        store = np.concatenate([level.reshape(-1, 4) for level in levels])
    info = np.zeros((len(levels), 3), dtype=np.int64)
    views, offset = [], 0
    for k, level in enumerate(levels):
        info[k] = offset, level.shape[1], level.shape[2]
        views.append(store[offset:offset + level[..., 0].size].reshape(level.shape))
        offset += level[..., 0].size
    return store, info, views


class Sampled:
    """What 2D textures and cube maps share: one packed store of all levels (built on
    first use), the GL sampler state and the tuple fragment programs receive."""

    def __init__(self, base: np.ndarray, wrap_s: int, wrap_t: int, min_filter: int,
                 mag_filter: int, seamless: bool, lod_bias: float):
        self.min_filter = enum("min_filter", min_filter, MIN_FILTERS)
        self.mag_filter = enum("mag_filter", mag_filter, MAG_FILTERS)
        self.wrap_s = enum("wrap_s", wrap_s, WRAP_MODES)
        self.wrap_t = enum("wrap_t", wrap_t, WRAP_MODES)
        self._params = np.array([self.wrap_s, self.wrap_t, self.min_filter, self.mag_filter,
                                 int(seamless), lod_bias_units(lod_bias)], dtype=np.int64)
        self._base: np.ndarray | None = base
        self._packed: tuple[np.ndarray, np.ndarray, list[np.ndarray]] | None = None

    @property
    def lod_bias(self) -> float:
        """GL_TEXTURE_LOD_BIAS as applied: added to every lookup's lambda (GL 4.6 eq. 8.6),
        textureLod's too. Fixed at construction (the sampler tuple holds it)."""
        return int(self._params[LOD_BIAS]) * LOD_BIAS_UNIT

    @property
    def mipmapped(self) -> bool:
        """True when the minification filter reads mip levels (so a chain exists)."""
        return self.min_filter in MIPMAPPED

    def _pack(self) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
        if self._packed is None:
            assert self._base is not None                # dropped only once packed
            levels = mip_chain(self._base) if self.mipmapped else [self._base]
            self._packed = pack_levels(levels)
            self._base = None                     # level 0 now lives in the packed store
        return self._packed

    def _level_views(self) -> list[np.ndarray]:
        return self._pack()[2]

    def _sample(self, name: str, points, lod, cube: bool) -> np.ndarray:
        """(N, 4) float64 samples of (N, 2) coordinates or (N, 3) directions ``points``."""
        points = _points(name, points, 3 if cube else 2)
        out = np.empty((len(points), 4))
        _sample_kernel(self.sampler(), points, _lods(lod, len(points)), cube, out)
        return out

    def sampler(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The tuple a fragment program receives for this texture: views of the one store
        (no copy), as ``softpipe.textures.sampling`` describes.

        Returns
        -------
        texels : (T, 4) float32
            Every level's (and face's) texels, RGBA, packed.
        levels : (L, 3) int64
            ``(offset, height, width)`` per mip level.
        params : (6,) int64
            ``(wrap_s, wrap_t, min_filter, mag_filter, seamless, lod_bias / 2^-32)``.
        """
        store, info, _ = self._pack()
        return store, info, self._params


class Texture2D(Sampled):
    """A 2D texture with GL's sampler state (glTexParameteri), stored once as float32 RGBA.

    Parameters
    ----------
    image : (H, W) or (H, W, C) array, C in 1..4, unsigned integers (/ (2^b - 1)) or float
        Row 0 is t = 0 (see the module docstring for rows, channels and values).
    wrap_s, wrap_t : REPEAT, CLAMP_TO_EDGE or MIRRORED_REPEAT
    min_filter : NEAREST, LINEAR or one of the four *_MIPMAP_* filters
    mag_filter : NEAREST or LINEAR
    lod_bias : GL_TEXTURE_LOD_BIAS, a finite float within +-MAX_TEXTURE_LOD_BIAS (16),
        added to the lambda of every lookup (``texture_2d`` and ``texture_2d_lod`` alike,
        GL 4.6 eq. 8.6), applied as the nearest multiple of 2^-32

    Attributes
    ----------
    width, height : int, of level 0
    lod_bias : float, the bias applied (read-only)
    levels : list of (h, w, 4) float32, level 0 first (views of the store); the whole
        chain only with a mipmapped ``min_filter``
    """

    def __init__(self, image: ArrayLike, wrap_s: int = REPEAT, wrap_t: int = REPEAT,
                 min_filter: int = LINEAR, mag_filter: int = LINEAR, lod_bias: float = 0.0):
        base = texel_image("image", image)
        self.height, self.width = base.shape[:2]
        super().__init__(base[None], wrap_s, wrap_t, min_filter, mag_filter, False, lod_bias)

    @property
    def levels(self) -> list[np.ndarray]:
        return [level[0] for level in self._level_views()]

    def sample(self, st: ArrayLike, lod: ArrayLike | None = None) -> np.ndarray:
        """GLSL ``textureLod(sampler2D, st, lod)`` for many points, by the same Numba code
        fragment programs run.

        Parameters
        ----------
        st : (N, 2) float texture coordinates (NaN and inf allowed: see sampling)
        lod : None (lambda_base 0: level 0 with the magnification filter, unless
            ``lod_bias`` moves lambda), a float or (N,) floats; ``lod_bias`` is added

        Returns
        -------
        (N, 4) float64 RGBA
        """
        return self._sample("st", st, lod, cube=False)

    def __repr__(self) -> str:
        return f"<Texture2D {self.width}x{self.height}, {len(self._level_views())} level(s)>"

    def _repr_png_(self) -> bytes:
        """Level 0 as a PNG for notebooks, t = 0 at the bottom
        (:func:`~softpipe.textures.preview.texture_picture`)."""
        from .preview import png_bytes, texture_picture
        return png_bytes(texture_picture(self))


def latlong_texture(image: ArrayLike, min_filter: int = LINEAR,
                    mag_filter: int = LINEAR) -> Texture2D:
    """A lat-long (Blinn-Newell) map: a Texture2D that wraps in u (REPEAT, across the
    seam at phi = 0) and clamps in v (CLAMP_TO_EDGE, at the poles); sample it with
    :func:`softpipe.textures.texture_latlong`.

    Parameters
    ----------
    image : (H, W) or (H, W, C) array, C in 1..4, unsigned integers (/ (2^b - 1)) or float
        Row 0 is v = 0, the direction (0, 0, -1).
    min_filter, mag_filter : GL filter enumerants, as for :class:`Texture2D`

    Returns
    -------
    Texture2D
        (H, W, 4) float32 texels.
    """
    return Texture2D(image, wrap_s=REPEAT, wrap_t=CLAMP_TO_EDGE, min_filter=min_filter,
                     mag_filter=mag_filter)


def _points(name: str, value, size: int) -> np.ndarray:
    """(N, size) float64 points; NaN and inf pass (the samplers define them)."""
    array = real_array(name, value)
    if array.ndim != 2 or array.shape[1] != size:
        raise ValueError(f"{name}: expected shape (N, {size}), got {array.shape}")
    return np.ascontiguousarray(array, dtype=np.float64)


def _lods(lod, n: int) -> np.ndarray:
    if lod is None:
        return np.zeros(n)
    lods = real_array("lod", lod).astype(np.float64, copy=False)
    if lods.ndim == 0:
        return np.full(n, float(lods))
    if lods.shape != (n,):
        raise ValueError(f"lod: expected None, a number or shape ({n},), got {lods.shape}")
    return np.ascontiguousarray(lods)


@njit(cache=True, error_model="numpy")
def _sample_kernel(sampler, points, lods, cube, out):
    for k in range(points.shape[0]):
        if cube:
            face, s, t = cube_face(points[k, 0], points[k, 1], points[k, 2])
        else:
            face, s, t = 0, points[k, 0], points[k, 1]
        r, g, b, a = sample_face(sampler, face, s, t, lods[k])
        out[k, 0], out[k, 1], out[k, 2], out[k, 3] = r, g, b, a

