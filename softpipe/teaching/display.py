"""Showing results in a notebook: a row of images as one PNG through ``IPython.display``
(:func:`softpipe.textures.preview.png_bytes` encodes it), pixels enlarged by whole
factors so nothing is smoothed, no plotting library needed. Outside a Jupyter kernel
(a script, a terminal) :func:`show` shows nothing.

    from softpipe.teaching.display import show
    show(ctx.read_pixels(), depth_image(ctx.read_depth()), titles=["colour", "depth"])
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..textures.preview import as_rgb8, png_bytes
from ..validation import integer


def row(images: Sequence, scale: int = 1, gap: int = 4) -> np.ndarray:
    """The images side by side, each enlarged ``scale`` times (nearest), bottoms aligned
    on a white background, ``gap`` white pixels apart: one (H, W, 3) uint8 image. Each
    image is anything :func:`~softpipe.textures.preview.as_rgb8` takes."""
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


def in_kernel() -> bool:
    """Whether this runs in a Jupyter kernel (IPython's ``get_ipython()`` has a kernel),
    the only place where ``IPython.display`` reaches a notebook; False without IPython."""
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    return getattr(get_ipython(), "kernel", None) is not None


def show(*images, titles: Sequence[str] | None = None, scale: int = 2, gap: int = 4) -> None:
    """Show the images in one row (:func:`row`) in the notebook, with the titles printed
    above them, left to right. Outside a Jupyter kernel (:func:`in_kernel`) the images
    are checked and nothing is shown or printed."""
    if titles is not None and len(titles) != len(images):
        raise ValueError(f"titles: expected {len(images)}, got {len(titles)}")
    picture = row(images, scale, gap)
    if not in_kernel():
        return
    from IPython.display import Image, display
    if titles:
        print("  |  ".join(titles) if len(titles) > 1 else titles[0])
    display(Image(data=png_bytes(picture), format="png"))
