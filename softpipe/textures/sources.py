"""Loaders for environment maps and decals: cube maps (six files or one cross image),
lat-long maps, decals, and a checker decal that needs no file.

Row conventions (see ``docs/envmaps.md``). Image files are read top row first.

- Cube faces (:func:`load_cube_map`, :func:`load_cross`): the file's top row is the face's
  row 0 (t = 0), as a GL program passes a face file to ``glTexImage2D`` unflipped. Face
  images follow the RenderMan convention of the GL table (GL 4.6 section 8.13, "Cube Map
  Texture Selection"): the side faces have the sky at the top and look mirrored from the
  cube's centre. This is also how :func:`softpipe.lecture.render_cube_map`'s
  faces come out when saved row 0 first.
- Lat-long maps (:func:`load_latlong`): the top row is row 0 (v = 0), the same layout
  :func:`~softpipe.textures.cube_to_latlong` writes, so saving and loading
  round-trips.
- Decals (:func:`load_decal`): flipped by default, so the picture's bottom row is t = 0
  and it shows upright on a quad whose texcoord (0, 0) is its lower-left corner (the
  convention of OBJ and trimesh UVs).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from os import PathLike, fspath
from typing import NamedTuple

import numpy as np

from ..validation import finite_vector, integer
from .cube import CubeMap
from .hdr_files import is_hdr_file, read_hdr
from .texture import MAX_TEXTURE_SIZE, Texture2D, latlong_texture


# -- loaders -------------------------------------------------------------------------
def read_image(name: str, path: str | PathLike) -> np.ndarray:
    """An image file as (H, W, 3 or 4), top row first, as a texture takes it.

    - Unsigned integer files are returned as stored (uint8, uint16): the texture divides
      them by 2^b - 1, so 8- and 16-bit files land in [0, 1] at their full precision.
    - Signed integer files (a 32-bit TIFF) are scaled by GL's signed-normalized rule,
      max(v / (2^(b-1) - 1), -1), to float32, and refused if any value is negative:
      texels read from a file are colours in [0, 1], and clamping would hide the data.
    - Float files are kept, as float32 (finite ones only).
    - Grey and grey-alpha files are expanded to RGB and RGBA (luminance).

    The size is read from the file's header first (Pillow reads it without decoding), so
    a file wider or taller than :data:`~softpipe.textures.texture.MAX_TEXTURE_SIZE` is
    refused before it is decoded, as is one beyond Pillow's decompression-bomb limit
    (2 x PIL.Image.MAX_IMAGE_PIXELS, 179 million pixels by default). Every failure is a
    ValueError naming ``name`` and the path and saying why in one line. imageio is
    imported here, not with softpipe (like the other writers and readers): 40 ms of
    every start-up.

    Radiance ``.hdr`` and OpenEXR ``.exr`` files are read by
    :func:`~softpipe.textures.hdr_files.read_hdr` instead (the extra ``hdr``; without it
    an ImportError names the file and ``pip install "softpipe[hdr]"``): float32,
    unclamped, the size checked from the header first as well.
    """
    image = read_hdr(name, path) if is_hdr_file(path) else _read_ldr(name, path)
    if image.ndim == 2:
        image = image[:, :, None]
    if image.ndim != 3 or image.shape[2] not in (1, 2, 3, 4):
        raise ValueError(f"{name}: expected an (H, W) or (H, W, 1..4) image, "
                         f"got shape {image.shape} from {path!s}")
    if image.size == 0:
        raise ValueError(f"{name}: {path!s} is an empty image")
    return _luminance_to_rgb(_texel_values(name, path, image))


def _read_ldr(name: str, path: str | PathLike) -> np.ndarray:
    """Any other image file, decoded by imageio and Pillow after the header's size check
    (:func:`read_image`'s rules)."""
    import imageio.v3 as iio
    from PIL import Image
    with warnings.catch_warnings():
        # softpipe's size limit is checked below; Pillow's warning (from 89 million
        # pixels) would only repeat it, as an error under `python -W error`
        warnings.simplefilter("ignore", Image.DecompressionBombWarning)
        try:
            header = _header(path)
        except Exception as error:                  # Pillow and the OS raise many kinds
            raise _unreadable(name, path, error) from None
        if header is not None and max(header.size) > MAX_TEXTURE_SIZE:
            raise ValueError(f"{name}: {path!s} is {header.size[0]}x{header.size[1]} pixels; "
                             f"a texture is at most {MAX_TEXTURE_SIZE} on a side "
                             "(MAX_TEXTURE_SIZE)")
        try:
            if header is not None and header.raw_mode in DEEP_PNG_MODES:
                image = _deep_png(path, header)
            else:
                image = np.asarray(iio.imread(fspath(path)))   # imageio: str or Path only
        except Exception as error:                  # so do imageio's plugins
            raise _unreadable(name, path, error) from None
    return image


class _Header(NamedTuple):
    size: tuple[int, int]
    """(width, height)."""
    raw_mode: str | None
    """Pillow's raw mode of a PNG (how its samples are stored), else None."""


def _header(path: str | PathLike) -> _Header | None:
    """What Pillow reads of the file's header (it decodes nothing yet), or None for a
    format Pillow does not know (imageio may have another plugin for it)."""
    from PIL import Image, UnidentifiedImageError
    try:
        with Image.open(fspath(path)) as image:   # Pillow < 10: str or Path only
            raw_mode = (image.tile[0][3] if image.format == "PNG" and len(image.tile) == 1
                        else None)
            return _Header(image.size, raw_mode)
    except UnidentifiedImageError:
        return None


DEEP_PNG_MODES = ("RGB;16B", "RGBA;16B", "LA;16B")
"""The raw modes of the 16-bit colour PNGs (RGB, RGBA, grey-alpha) that Pillow, which
has no 16-bit colour mode, decodes to 8 bits per sample (imageio reads them so too)."""


def _deep_png(path: str | PathLike, header: _Header) -> np.ndarray:
    """A 16-bit RGB, RGBA or grey-alpha PNG at full precision, (H, W, C) uint16.

    Pillow's decoder undoes the PNG filters and the interlacing and then keeps the high
    byte of each big-endian sample. Decoding the same data as little-endian samples
    ("RGB;16L") keeps the other byte, the low one; a grey-alpha pixel's four bytes come
    whole under the raw mode "RGBA".
    """
    assert header.raw_mode is not None              # one of DEEP_PNG_MODES
    if header.raw_mode == "LA;16B":
        grey_alpha = _decoded_as(path, "RGBA").astype(np.uint16)
        return (grey_alpha[..., 0::2] << 8) | grey_alpha[..., 1::2]
    high = _decoded_as(path, header.raw_mode).astype(np.uint16)
    return (high << 8) | _decoded_as(path, header.raw_mode.replace("16B", "16L"))


def _decoded_as(path: str | PathLike, raw_mode: str) -> np.ndarray:
    """The PNG's pixels as Pillow unpacks them from ``raw_mode`` into its image mode."""
    from PIL import Image
    with Image.open(fspath(path)) as image:
        (codec, extents, offset, _), = image.tile
        image.tile = [(codec, extents, offset, raw_mode)]
        image.load()
        return np.asarray(image)


def _unreadable(name: str, path: str | PathLike, error: Exception) -> ValueError:
    """The one-line ValueError for a file that could not be read at all."""
    text = str(error).strip()
    reason = (error.strerror if isinstance(error, OSError) and error.strerror
              else text.splitlines()[0] if text else type(error).__name__)
    return ValueError(f"{name}: cannot read {path!s}: {reason}")


def _texel_values(name: str, path: str | PathLike, image: np.ndarray) -> np.ndarray:
    """The decoded pixels as :func:`read_image` returns them (its docstring's rules)."""
    if np.issubdtype(image.dtype, np.unsignedinteger):
        return image
    if image.dtype == np.bool_:                     # a 1-bit file
        return image.astype(np.float32)
    if np.issubdtype(image.dtype, np.signedinteger):
        lowest = image.min()
        if lowest < 0:
            raise ValueError(f"{name}: {path!s} is a signed {8 * image.itemsize}-bit image with "
                             f"negative values (down to {lowest}); texels read from files are "
                             "colours in [0, 1]: store it unsigned or as floats")
        return np.divide(image, np.float32(np.iinfo(image.dtype).max), dtype=np.float32)
    if not np.issubdtype(image.dtype, np.floating):
        raise ValueError(f"{name}: cannot read {path!s}: unsupported pixel type {image.dtype}")
    if not np.all(np.isfinite(image)):
        raise ValueError(f"{name}: {path!s} contains NaN or infinite texels")
    return image.astype(np.float32, copy=False)


def _luminance_to_rgb(image: np.ndarray) -> np.ndarray:
    """A grey (1 channel) or grey-alpha (2) image as RGB or RGBA: image files store
    luminance, where the texture core would read 1 and 2 channels as GL's RED and RG."""
    if image.shape[2] > 2:
        return image
    return np.concatenate([np.repeat(image[:, :, :1], 3, axis=2), image[:, :, 1:]], axis=2)


def _face(name: str, image: np.ndarray, size: int | None, channels: int | None) -> None:
    height, width, c = image.shape
    if height != width:
        raise ValueError(f"{name}: cube faces must be square, got {width}x{height}")
    if size is not None and (height, c) != (size, channels):
        raise ValueError(f"{name}: every face must be {size}x{size} with {channels} "
                         f"channels like the first, got {width}x{height} with {c}")


def load_cube_map(paths: Sequence[str | PathLike], **cube_options) -> CubeMap:
    """A cube map from six square image files of one size, in GL order +X, -X, +Y, -Y,
    +Z, -Z; each file's top row is the face's row 0 (t = 0), unflipped, as GL programs
    upload face files (module docstring).

    Parameters
    ----------
    paths : sequence of 6 paths
        Square images of one size and channel count (any format imageio reads).
    **cube_options
        ``min_filter``, ``mag_filter``, ``seamless``: passed to :class:`CubeMap`.

    Returns
    -------
    CubeMap
        Faces (6, N, N, 4) float32 (8- and 16-bit files scaled to [0, 1]).
    """
    if isinstance(paths, (str, PathLike)) or not isinstance(paths, Sequence):
        raise TypeError("paths: expected a sequence of six image paths")
    if len(paths) != 6:
        raise ValueError(f"paths: expected six faces (+X, -X, +Y, -Y, +Z, -Z), "
                         f"got {len(paths)}")
    faces: list[np.ndarray] = []
    for k, path in enumerate(paths):
        image = read_image(f"paths[{k}]", path)
        _face(f"paths[{k}]", image, *((None, None) if k == 0 else faces[0].shape[1:]))
        faces.append(image)
    return CubeMap(faces, **cube_options)          # each face scaled by its own file's depth


CROSS_CELLS = {
    # face: (row, column) in the cross, top row first
    "horizontal": ((1, 2), (1, 0), (0, 1), (2, 1), (1, 1), (1, 3)),
    "vertical": ((1, 2), (1, 0), (0, 1), (2, 1), (1, 1), (3, 1)),
}
"""Where the six GL faces (+X, -X, +Y, -Y, +Z, -Z) lie in a cross image, in face
cells. Horizontal cross (4 x 3 cells)::

        +Y
    -X  +Z  +X  -Z
        -Y

vertical cross (3 x 4 cells): the same, with -Z below -Y instead, rotated by 180 degrees.
Each face is stored as the GL face image (row 0 = t = 0 at the top of its cell), so the
unfolded cube is continuous across every shared edge; the vertical cross's -Z is turned
half a circle so that its edge with -Y joins too."""


def cross_layout(width: int, height: int, name: str = "cross") -> tuple[str, int]:
    """("horizontal" or "vertical", face size) of a cross image, else ValueError."""
    if width * 3 == height * 4 and width % 4 == 0:
        return "horizontal", width // 4
    if width * 4 == height * 3 and width % 3 == 0:
        return "vertical", width // 3
    raise ValueError(f"{name}: a cross image must be 4:3 (horizontal) or 3:4 (vertical) "
                     f"with whole square faces, got {width}x{height}")


def load_cross(path: str | PathLike, **cube_options) -> CubeMap:
    """A cube map from one horizontal (4:3) or vertical (3:4) cross image, laid out as
    ``CROSS_CELLS`` says.

    Parameters
    ----------
    path : path of an image file
        (3N, 4N) or (4N, 3N) pixels, top row first.
    **cube_options
        Passed to :class:`CubeMap`.

    Returns
    -------
    CubeMap
        Faces (6, N, N, 4) float32.
    """
    image = read_image("path", path)
    layout, size = cross_layout(image.shape[1], image.shape[0], "path")
    faces = np.stack([image[r * size:(r + 1) * size, c * size:(c + 1) * size]
                      for r, c in CROSS_CELLS[layout]])
    if layout == "vertical":
        faces[5] = faces[5][::-1, ::-1]
    return CubeMap(faces, **cube_options)


def cube_to_cross(cube: CubeMap, layout: str = "horizontal") -> np.ndarray:
    """The cube's faces as a cross image (the inverse of :func:`load_cross`).

    Parameters
    ----------
    cube : CubeMap
        Its level-0 faces, N x N.
    layout : "horizontal" or "vertical"

    Returns
    -------
    (3N, 4N, 4) or (4N, 3N, 4) float32
        Top row first; cells without a face are transparent black.
    """
    if layout not in CROSS_CELLS:
        raise ValueError(f"layout: expected 'horizontal' or 'vertical', got {layout!r}")
    faces = np.asarray(cube.faces)
    n = faces.shape[1]
    rows, cols = (3, 4) if layout == "horizontal" else (4, 3)
    image = np.zeros((rows * n, cols * n, 4), dtype=np.float32)
    for k, (r, c) in enumerate(CROSS_CELLS[layout]):
        face = faces[k][::-1, ::-1] if layout == "vertical" and k == 5 else faces[k]
        image[r * n:(r + 1) * n, c * n:(c + 1) * n] = face
    return image


def load_latlong(path: str | PathLike, **filters) -> Texture2D:
    """A lat-long map from one image file: its top row is row 0 (v = 0, the pole
    r = (0, 0, -1)), as :func:`~softpipe.textures.cube_to_latlong` lays it out;
    REPEAT in u, CLAMP_TO_EDGE in v.

    Parameters
    ----------
    path : path of an image file
        (H, W) grey, grey-alpha, RGB or RGBA.
    **filters
        ``min_filter``, ``mag_filter`` (default LINEAR).

    Returns
    -------
    Texture2D
        (H, W, 4) float32 texels, the file's top row first.
    """
    return latlong_texture(read_image("path", path), **filters)


def load_decal(path: str | PathLike, flip: bool = True, **texture_options) -> Texture2D:
    """A decal texture (the Cg programs' ``decalMap``) from any image file.

    With ``flip`` (default) the picture's bottom row becomes t = 0, so it shows upright
    under texcoords with (0, 0) at the picture's lower left (OBJ and trimesh UVs);
    ``flip=False`` keeps the file's top row at t = 0.

    Parameters
    ----------
    path : path of an image file
    flip : bool
        Store the picture's bottom row as row 0 (t = 0).
    **texture_options
        Wrap modes and filters for :class:`Texture2D` (its defaults otherwise).

    Returns
    -------
    Texture2D
        (H, W, 4) float32 texels.
    """
    image = read_image("path", path)
    return Texture2D(image[::-1] if flip else image, **texture_options)


def checker_decal(size: int = 256, cells: int = 8,
                  colors=((0.9, 0.9, 0.85), (0.25, 0.3, 0.45)),
                  **texture_options) -> Texture2D:
    """A procedural decal: ``size`` x ``size`` texels of ``cells`` x ``cells`` squares
    alternating between two RGB(A) ``colors``, the first at texel (0, 0) (t = 0).

    Parameters
    ----------
    size : int
        The side in texels.
    cells : int
        Squares along each side (1..size).
    colors : two (3,) or (4,) float colours
        RGB colours get alpha 1.
    **texture_options
        Wrap modes and filters for :class:`Texture2D`.

    Returns
    -------
    Texture2D
        (size, size, 4) float32 texels.
    """
    size, cells = integer("size", size, 1), integer("cells", cells, 1)
    if cells > size:
        raise ValueError(f"cells: at most size ({size}) cells, got {cells}")
    if not isinstance(colors, (tuple, list)) or len(colors) != 2:
        raise ValueError(f"colors: expected two RGB or RGBA colours, got {colors!r}")
    palette = np.ones((2, 4))
    for k, color in enumerate(colors):
        color = finite_vector(f"colors[{k}]", color, (3, 4))
        palette[k, :len(color)] = color
    cell = np.arange(size) * cells // size
    image = palette[(cell[:, None] + cell[None, :]) % 2]
    return Texture2D(image.astype(np.float32), **texture_options)  # RGB: alpha 1
