"""Showing results in a notebook: a row of images as one PNG through ``IPython.display``
(imageio encodes it), pixels enlarged by whole factors so nothing is smoothed, no plotting
library needed.

    from softpipe.teaching.display import show
    show(ctx.read_pixels(), depth_image(ctx.read_depth()), titles=["colour", "depth"])
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..validation import integer


def as_rgb8(image) -> np.ndarray:
    """(H, W) grey, (H, W, 3) RGB or (H, W, 4) RGBA, uint8 or float in [0, 1] (clamped;
    NaN black) -> (H, W, 3) uint8. Alpha is dropped: softpipe's images are opaque."""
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
    values = np.nan_to_num(image.astype(np.float64), nan=0.0, posinf=1.0, neginf=0.0)
    return np.rint(np.clip(values, 0.0, 1.0) * 255.0).astype(np.uint8)


def row(images: Sequence, scale: int = 1, gap: int = 4) -> np.ndarray:
    """The images side by side, each enlarged ``scale`` times (nearest), bottoms aligned
    on a white background, ``gap`` white pixels apart: one (H, W, 3) uint8 image."""
    scale, gap = integer("scale", scale, minimum=1), integer("gap", gap, minimum=0)
    tiles = [np.repeat(np.repeat(as_rgb8(image), scale, axis=0), scale, axis=1)
             for image in images]
    if not tiles:
        raise ValueError("images: expected at least one image")
    height = max(tile.shape[0] for tile in tiles)
    width = sum(tile.shape[1] for tile in tiles) + gap * (len(tiles) - 1)
    out = np.full((height, width, 3), 255, dtype=np.uint8)
    x = 0
    for tile in tiles:
        out[height - tile.shape[0]:, x:x + tile.shape[1]] = tile
        x += tile.shape[1] + gap
    return out


def png(image) -> bytes:
    """The image (anything :func:`as_rgb8` takes) as PNG bytes."""
    import imageio.v3 as iio
    return iio.imwrite("<bytes>", as_rgb8(image), extension=".png")


def show(*images, titles: Sequence[str] | None = None, scale: int = 2, gap: int = 4) -> None:
    """Show the images in one row (:func:`row`) in the notebook, with the titles printed
    above them, left to right (outside IPython: nothing)."""
    if titles is not None and len(titles) != len(images):
        raise ValueError(f"titles: expected {len(images)}, got {len(titles)}")
    data = png(row(images, scale, gap))
    try:
        from IPython.display import Image, display
    except ImportError:
        return
    if titles:
        print("  |  ".join(titles) if len(titles) > 1 else titles[0])
    display(Image(data=data, format="png"))
