"""Environment maps rendered by the pipeline itself: the lecture's cube map, "camera at
the centre of a cube, the environment projected onto the six faces; any renderer can
produce it in real time" (section 1b), made with six softpipe frames.

The conversions between cube, lat-long and sphere maps sample textures only and live in
:mod:`softpipe.textures.envmaps`; this module draws, so it sits above the Context.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import constants as gl
from ..context import Context
from ..textures.cube import CubeMap
from ..textures.envmaps import FACE_AXES
from ..validation import finite_vector, integer, positive_finite


def render_cube_map(scene_callback: Callable[[Context], None], center, size: int,
                    near: float = 0.05, far: float = 100.0, hdr: bool = False, *,
                    min_filter: int = gl.LINEAR, mag_filter: int = gl.LINEAR,
                    seamless: bool = False) -> CubeMap:
    """Render the scene around ``center`` into a cube map with softpipe itself.

    For each face f (GL order +X, -X, +Y, -Y, +Z, -Z) a fresh ``size`` x ``size``
    :class:`~softpipe.Context` (``hdr`` as given) is cleared to transparent black (colour and
    depth), gets ``DEPTH_TEST`` enabled, the projection ``perspective(90, 1, near, far)``
    and the modelview ``look_at(center, center + forward_f, up_f)`` of ``FACE_AXES``,
    and is passed to ``scene_callback(ctx)``, which draws the scene (it may clear again,
    change any state, push and pop the modelview; it should not reset the projection).

    Why these cameras: the GL table puts the direction r on face f at
    ``s = (sc/|ma| + 1)/2``, ``t = (tc/|ma| + 1)/2``; the camera's window x and y
    are ``(x_ndc + 1) size/2`` with ``x_ndc = (r.right)/(r.forward) = sc/|ma|``, likewise
    y, so pixel (i, j) with its centre at window (i + 0.5, j + 0.5) is exactly texel
    (i, j). The framebuffer's rows are bottom-first, i.e. row 0 is t = 0, so the face is
    ``read_pixels_float()[::-1]`` (read_pixels returns the top row first). Seen from the
    centre, side faces have the sky up and are mirrored left-right: the RenderMan
    convention that GL's table encodes.

    Parameters
    ----------
    scene_callback : callable(Context) -> None
    center : (3,) float
        The camera position, world space.
    size : int
        Face size in texels (= pixels).
    near, far : float
        The clip planes of the face frusta (0 < near < far).
    hdr : bool
        Float colour buffers (unclamped values) instead of 8-bit ones.
    min_filter, mag_filter, seamless
        Passed to :class:`~softpipe.textures.CubeMap`.

    Returns
    -------
    CubeMap
        Faces (6, size, size, 4) float32.
    """
    if not callable(scene_callback):
        raise TypeError(f"scene_callback: expected a callable(ctx), "
                        f"got {type(scene_callback).__name__}")
    center = finite_vector("center", center, 3)
    size = integer("size", size, 1)
    near, far = positive_finite("near", near), positive_finite("far", far)
    if not near < far:
        raise ValueError(f"near, far: need near < far, got {near}, {far}")
    faces = np.empty((6, size, size, 4), dtype=np.float32)
    for face, (forward, _, up) in enumerate(FACE_AXES):
        ctx = Context(size, size, hdr=hdr)
        ctx.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT)
        ctx.enable(gl.DEPTH_TEST)
        ctx.matrix_mode(gl.PROJECTION)
        ctx.perspective(90.0, 1.0, near, far)
        ctx.matrix_mode(gl.MODELVIEW)
        ctx.look_at(center, center + forward, up)
        scene_callback(ctx)
        faces[face] = ctx.read_pixels_float()[::-1]
    return CubeMap(faces, min_filter=min_filter, mag_filter=mag_filter, seamless=seamless)
