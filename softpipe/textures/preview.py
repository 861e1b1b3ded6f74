"""Pictures for notebooks: any image as 8-bit RGB and as PNG bytes, a texture's level 0
and a cube map as a labelled cross. They are the ``_repr_png_`` of
:class:`~softpipe.Context`, :class:`~softpipe.textures.Texture2D` and
:class:`~softpipe.textures.CubeMap`, and what :func:`softpipe.teaching.display.show`
encodes; they live here, the lowest layer that shows images, so every layer above may
use them.
"""

from __future__ import annotations

import numpy as np

from .cube import FACE_NAMES, CubeMap
from .sources import CROSS_CELLS, cube_to_cross
from .texture import Texture2D

CROSS_MIN_FACE = 64
"""The smallest face side of :func:`labelled_cross`, in pixels: smaller cube maps are
enlarged by a whole factor (nearest) so that the labels fit."""


def as_rgb8(image) -> np.ndarray:
    """(H, W) grey, (H, W, 3) RGB or (H, W, 4) RGBA, uint8 or float in [0, 1] (clamped;
    NaN black) -> (H, W, 3) uint8, rint(255 v) in float32 (one copy of the image, which
    is then converted in place). Alpha is dropped: softpipe's images are opaque."""
    image = np.asarray(image)
    if image.ndim == 2:
        image = image[..., None]
    if image.ndim != 3 or image.shape[2] not in (1, 3, 4):
        raise ValueError(f"image: expected (H, W), (H, W, 3) or (H, W, 4), got {image.shape}")
    image = image[..., :3] if image.shape[2] != 1 else np.repeat(image, 3, axis=2)
    if image.dtype == np.uint8:
        return image
    if image.dtype.kind not in "fiub":
        raise ValueError(f"image: expected numbers, got {image.dtype}")
    values = image.astype(np.float32)
    np.nan_to_num(values, copy=False, nan=0.0, posinf=1.0, neginf=0.0)
    np.clip(values, 0.0, 1.0, out=values)
    values *= 255.0
    return np.rint(values, out=values).astype(np.uint8)


def png_bytes(image) -> bytes:
    """The image (anything :func:`as_rgb8` takes) as PNG bytes, through imageio."""
    import imageio.v3 as iio
    return iio.imwrite("<bytes>", as_rgb8(image), extension=".png")


def texture_picture(texture: Texture2D) -> np.ndarray:
    """Level 0 of ``texture`` as (H, W, 3) uint8 with t = 0 at the **bottom** (texture
    space drawn with s to the right and t up), so a decal from ``load_decal`` shows
    upright."""
    return as_rgb8(texture.levels[0][::-1])


def labelled_cross(cube: CubeMap) -> np.ndarray:
    """The cube's level 0 as :func:`~softpipe.textures.cube_to_cross`'s horizontal cross
    (each face as stored, row 0 at the top of its cell), the empty cells white, each
    face's name (+X ... -Z) in white on black in its cell's top-left corner. Faces under
    :data:`CROSS_MIN_FACE` pixels are enlarged by a whole factor first.

    Returns
    -------
    (3 M, 4 M, 3) uint8
        M = N k, the face side N times the enlargement k >= 1.
    """
    enlarge = -(-CROSS_MIN_FACE // cube.size)                   # ceil: 1 from 64 up
    picture = as_rgb8(cube_to_cross(cube))
    if enlarge > 1:
        picture = np.repeat(np.repeat(picture, enlarge, axis=0), enlarge, axis=1)
    side = cube.size * enlarge
    picture[_empty_cells(side)] = 255
    scale = max(1, side // CROSS_MIN_FACE)
    for name, (row, column) in zip(FACE_NAMES, CROSS_CELLS["horizontal"], strict=True):
        glyphs = _label(name, scale)
        box = picture[row * side:row * side + glyphs.shape[0] + 2 * scale,
                      column * side:column * side + glyphs.shape[1] + 2 * scale]
        box[...] = 0
        box[scale:scale + glyphs.shape[0], scale:scale + glyphs.shape[1]][glyphs] = 255
    return picture


def _empty_cells(side: int) -> np.ndarray:
    """(3 side, 4 side) bool: True in the cells of the horizontal cross without a face."""
    cells = np.ones((3, 4), dtype=bool)
    for row, column in CROSS_CELLS["horizontal"]:
        cells[row, column] = False
    return np.repeat(np.repeat(cells, side, axis=0), side, axis=1)


def _label(text: str, scale: int) -> np.ndarray:
    """``text`` in Pillow's default font as a bool mask (ink True), each pixel enlarged to
    ``scale`` x ``scale``."""
    from PIL import Image, ImageDraw
    left, top, right, bottom = ImageDraw.Draw(Image.new("L", (1, 1))).textbbox((0, 0), text)
    image = Image.new("L", (int(right - left), int(bottom - top)))
    ImageDraw.Draw(image).text((-left, -top), text, fill=255)
    ink = np.asarray(image) >= 128
    return np.repeat(np.repeat(ink, scale, axis=0), scale, axis=1)
