"""Cube maps (GL 4.6 section 8.13; the lecture's section 1b): six square faces in GL's
order +X, -X, +Y, -Y, +Z, -Z, a face chosen by the direction's major axis.

Each face is an image as glTexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + k, ...) takes it:
row 0 is t = 0, and (s, t) on a face come from GL's table
(:func:`softpipe.textures.sampling.cube_face`). Seen from the cube's centre the faces
therefore look mirrored (the RenderMan convention GL follows). Filtering clamps at each
face's edges (GL_CLAMP_TO_EDGE), unless ``seamless=True`` (GL_TEXTURE_CUBE_MAP_SEAMLESS),
where LINEAR filters across edges into the adjacent face.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..constants import CLAMP_TO_EDGE, LINEAR
from ..validation import boolean
from .texture import Sampled, texel_image

FACE_NAMES = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")


class CubeMap(Sampled):
    """A cube map texture, stored once as float32 RGBA (all faces and levels packed).

    Parameters
    ----------
    faces : (6, N, N) or (6, N, N, C) array, or a sequence of 6 (N, N[, C]) images
        C in 1..4, unsigned integers (/ (2^b - 1)) or float; GL order +X, -X, +Y, -Y,
        +Z, -Z; row 0 of each is t = 0. Channels expand as for :class:`Texture2D`.
    min_filter : NEAREST, LINEAR or a *_MIPMAP_* filter (then a mip chain is built)
    mag_filter : NEAREST or LINEAR
    seamless : GL_TEXTURE_CUBE_MAP_SEAMLESS: LINEAR filtering across face edges
    lod_bias : GL_TEXTURE_LOD_BIAS, as for :class:`Texture2D`: added to lambda of every
        lookup (``texture_cube``'s lambda 0 and ``texture_cube_lod``'s lod alike)

    Attributes
    ----------
    size : int, the side of level 0's faces
    lod_bias : float, the bias applied (read-only)
    faces : (6, N, N, 4) float32, level 0 (a view of the store)
    levels : list of (6, n, n, 4) float32 views, level 0 first
    """

    def __init__(self, faces: ArrayLike | Sequence[ArrayLike], min_filter: int = LINEAR,
                 mag_filter: int = LINEAR, seamless: bool = False, lod_bias: float = 0.0):
        seamless = boolean("seamless", seamless)
        if isinstance(faces, np.ndarray):
            base = texel_image("faces", faces, faces=True)
            if base.shape[0] != 6:
                raise ValueError(f"faces: expected 6 faces (+X, -X, +Y, -Y, +Z, -Z), got "
                                 f"shape {faces.shape}")
        else:
            if not isinstance(faces, Sequence) or len(faces) != 6:
                raise ValueError("faces: expected a (6, N, N, C) array or a sequence of 6 "
                                 "images (+X, -X, +Y, -Y, +Z, -Z)")
            images = [texel_image(f"faces[{k}]", face) for k, face in enumerate(faces)]
            shapes = {image.shape for image in images}
            if len(shapes) != 1:
                raise ValueError(f"faces: all six faces must have the same size, got "
                                 f"{[image.shape[:2] for image in images]}")
            base = np.stack(images)
        if base.shape[1] != base.shape[2]:
            raise ValueError(f"faces: cube map faces must be square, got "
                             f"{base.shape[1]}x{base.shape[2]}")
        self.size = base.shape[1]
        self.seamless = seamless
        super().__init__(base, CLAMP_TO_EDGE, CLAMP_TO_EDGE, min_filter, mag_filter, seamless,
                         lod_bias)

    @property
    def faces(self) -> np.ndarray:
        return self._level_views()[0]

    @property
    def levels(self) -> list[np.ndarray]:
        return self._level_views()

    def sample(self, directions: ArrayLike, lod: ArrayLike | None = None) -> np.ndarray:
        """GLSL ``textureLod(samplerCube, r, lod)`` for many directions, by the same Numba
        code as :func:`softpipe.textures.texture_cube_lod`.

        Parameters
        ----------
        directions : (N, 3) floats, any length (the zero vector, NaN, inf allowed)
        lod : None (lambda_base 0: level 0 with the magnification filter, unless
            ``lod_bias`` moves lambda), a float or (N,) floats; ``lod_bias`` is added

        Returns
        -------
        (N, 4) float64 RGBA
        """
        return self._sample("directions", directions, lod, cube=True)

    def __repr__(self) -> str:
        return (f"<CubeMap {self.size}x{self.size}, {len(self._level_views())} level(s)"
                f"{', seamless' if self.seamless else ''}>")

    def _repr_png_(self) -> bytes:
        """Level 0 as a PNG for notebooks: the horizontal cross with the faces' names
        (:func:`~softpipe.textures.preview.labelled_cross`)."""
        from .preview import labelled_cross, png_bytes
        return png_bytes(labelled_cross(self))
