"""Conversions between the three kinds of environment map, the directions of their
texel centres, and the normalization cube map of the bump-mapping program.

The lecture (section 1, "Környezet leképezés") names three maps:

- the **cube map** (1b): "camera at the centre of a cube, the environment projected onto
  the six faces; any renderer can produce it in real time".
  :func:`softpipe.lecture.render_cube_map` renders the six faces with the pipeline
  (it draws, so it sits above the Context), with 90-degree frusta oriented by the GL
  face table (GL 4.6 section 8.13, table 8.19 "Selection of cube map images"), whose
  cameras are ``FACE_AXES`` here;
- the **lat-long** map of Blinn and Newell (1a, "szélességi-hosszúsági leképezés"):
  :func:`~.cube_to_latlong` and :func:`~.latlong_to_cube`;
- the **sphere map** (1c, "gömbtérkép"): "for synthetic scenes made by ray tracing or by
  projecting the cube map images onto the sphere" - :func:`~.sphere_map_by_ray_tracing`
  and :func:`~.cube_to_sphere_map` (and back, :func:`~.sphere_map_to_cube`), with the
  GL_SPHERE_MAP texgen of GL 2.1 section 2.11.4.

The lecture's bump program (section 2, C8E2f_bumpSurf) reads a **normalization cube map**:
:func:`~.normalization_cube_map`.

Every map here is a texture object: cube maps are :class:`~softpipe.textures.CubeMap`,
lat-long and sphere maps :class:`~softpipe.textures.Texture2D` (row 0 is t = 0). Each
texel is computed at its centre's direction; all per-texel work is vectorized NumPy (or
the texture core's Numba code).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import njit, prange

from .. import constants as gl
from ..fork_safety import check_not_forked
from ..validation import float_array, integer
from .cube import CubeMap
from .latlong import latlong_coords
from .sampling import cube_direction
from .spheremap import sphere_map_coords
from .texture import Texture2D, latlong_texture


def _face_axes() -> np.ndarray:
    axes = np.empty((6, 3, 3))
    for face in range(6):
        centre = np.array(cube_direction.py_func(face, 0.5, 0.5))
        axes[face] = (centre, np.array(cube_direction.py_func(face, 1.0, 0.5)) - centre,
                      np.array(cube_direction.py_func(face, 0.5, 1.0)) - centre)
    return axes


FACE_AXES = _face_axes()
"""(6, 3, 3): for each face in GL order, the unit vectors ``forward`` (the major axis
with its sign), ``right`` (the direction in which sc grows) and ``up`` (tc grows), read
off GL's face table (:func:`cube_direction`, its inverse): a direction on face f is
``|ma| (forward + sc/|ma| right + tc/|ma| up)``. For +X: forward (1, 0, 0), right
(0, 0, -1), up (0, -1, 0). Each triple is a right-handed camera basis
(``right = forward x up``), so ``look_at(c, c + forward, up)`` is the camera of that face."""


def cube_texel_directions(size: int) -> np.ndarray:
    """Unit directions of the texel centres of a cube map with ``size`` x ``size`` faces.

    Parameters
    ----------
    size : int
        The faces' side in texels (>= 1).

    Returns
    -------
    (6, size, size, 3) float64
        ``[f, j, i]`` is the direction of face f's texel in column i (s = (i + 0.5)/size)
        and row j (t = (j + 0.5)/size): :func:`cube_direction`, normalized.
    """
    check_not_forked()
    return _cube_texel_directions(integer("size", size, 1))


@njit(parallel=True, cache=True)
def _cube_texel_directions(size):
    out = np.empty((6, size, size, 3))
    for face in prange(6):
        for j in range(size):
            for i in range(size):
                x, y, z = cube_direction(face, (i + 0.5) / size, (j + 0.5) / size)
                norm = math.sqrt(x * x + y * y + z * z)
                out[face, j, i, 0], out[face, j, i, 1] = x / norm, y / norm
                out[face, j, i, 2] = z / norm
    return out


# -- lat-long ------------------------------------------------------------------------
def latlong_directions(width: int, height: int) -> np.ndarray:
    """Unit directions of the texel centres of a ``width`` x ``height`` lat-long map.

    The inverse of :func:`latlong_coords` (rho = arccos(-r_z) = pi v, phi =
    atan2(r_y, r_x) = 2 pi u): ``r = (sin rho cos phi, sin rho sin phi, -cos rho)``.

    Parameters
    ----------
    width, height : int
        The map's size in texels (>= 1 each).

    Returns
    -------
    (height, width, 3) float64
        ``[j, i]`` at u = (i + 0.5)/width, v = (j + 0.5)/height (row 0 is v = 0, the
        pole r = (0, 0, -1)).
    """
    width, height = integer("width", width, 1), integer("height", height, 1)
    phi = 2.0 * np.pi * (np.arange(width) + 0.5) / width
    rho = np.pi * (np.arange(height) + 0.5) / height
    sin_rho = np.sin(rho)[:, None]
    return np.stack([sin_rho * np.cos(phi)[None, :], sin_rho * np.sin(phi)[None, :],
                     np.broadcast_to(-np.cos(rho)[:, None], (height, width))], axis=-1)


@njit(parallel=True, cache=True)
def _per_direction(coords, directions):
    """(N, 3) directions -> (N, 2) texture coordinates by ``coords(rx, ry, rz)``, one of
    the texture core's Numba mappings (lat-long or sphere map)."""
    uv = np.empty((directions.shape[0], 2))
    for k in prange(directions.shape[0]):
        uv[k, 0], uv[k, 1] = coords(directions[k, 0], directions[k, 1], directions[k, 2])
    return uv


def cube_to_latlong(cube: CubeMap, width: int, height: int) -> Texture2D:
    """Resample a cube map into a Blinn-Newell lat-long map (slide 1a).

    Each texel is ``cube.sample`` (the cube's own filters) of its centre's direction
    (:func:`latlong_directions`).

    Parameters
    ----------
    cube : CubeMap
    width, height : int
        The lat-long map's size in texels.

    Returns
    -------
    Texture2D
        ``height`` x ``width``, RGBA, wrap_s REPEAT (u wraps at the seam), wrap_t
        CLAMP_TO_EDGE (v clamps at the poles), LINEAR filters. Row 0 is v = 0, the
        direction (0, 0, -1); its texels are the texture's stored image.
    """
    if not isinstance(cube, CubeMap):
        raise TypeError(f"cube: expected a CubeMap, got {type(cube).__name__}")
    directions = latlong_directions(width, height)
    image = cube.sample(directions.reshape(-1, 3)).reshape(*directions.shape[:2], 4)
    return latlong_texture(image)


def latlong_to_cube(latlong, size: int) -> CubeMap:
    """Resample a lat-long map into a cube map of ``size`` x ``size`` faces.

    Each cube texel is the lat-long map at :func:`latlong_coords` of its centre's
    direction (:func:`cube_texel_directions`).

    Parameters
    ----------
    latlong : Texture2D, or (H, W) or (H, W, C) array
        A Texture2D is sampled with its own wrap modes and filters; an image (C in 1..4,
        uint8 or float, row 0 at v = 0) with REPEAT in u, CLAMP_TO_EDGE in v and LINEAR
        filtering.
    size : int
        The cube's faces' side in texels.

    Returns
    -------
    CubeMap
        Faces (6, size, size, 4) float32, LINEAR filters, not seamless.
    """
    texture = latlong if isinstance(latlong, Texture2D) else latlong_texture(latlong)
    directions = cube_texel_directions(size).reshape(-1, 3)
    faces = texture.sample(_per_direction(latlong_coords, directions))
    return CubeMap(faces.reshape(6, size, size, 4).astype(np.float32))


# -- sphere maps ---------------------------------------------------------------------
VIEW_RAY = np.array([0.0, 0.0, -1.0])
"""The sphere map's viewing direction: the mirror sphere is seen orthographically along
-z (eye space), so the rim and everything outside the disk see r = (0, 0, -1)."""


def _reflect(incident: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """reflect(I, N) = I - 2 N (N.I) over the last axis (slide 1b)."""
    return incident - 2.0 * np.sum(normal * incident, axis=-1, keepdims=True) * normal


def _texel_centres(size: int, samples: int = 1) -> np.ndarray:
    """(size*samples,) coordinates in [-1, 1] of a size x size map's texel centres,
    or of ``samples`` stratified sub-texel centres per texel."""
    n = size * samples
    return (np.arange(n) + 0.5) / n * 2.0 - 1.0


def sphere_map_directions(size: int) -> np.ndarray:
    """The direction each texel centre of a GL_SPHERE_MAP map stands for.

    GL 2.1 section 2.11.4 maps r to ``s = r_x/m + 1/2``, ``t = r_y/m + 1/2`` with
    ``m = 2 sqrt(r_x^2 + r_y^2 + (r_z + 1)^2)``; the inverse: ``n = (2s - 1, 2t - 1,
    sqrt(1 - n_x^2 - n_y^2))`` is the sphere's normal there ("gömbtérkép": the normal lies
    half-way between r and the eye direction) and ``r = reflect((0, 0, -1), n)``.
    Texel centres outside the unit disk (n_x^2 + n_y^2 > 1) get r = (0, 0, -1), the limit
    at the rim and what an orthographic camera sees past the ball.

    Parameters
    ----------
    size : int
        The map's side in texels (>= 1).

    Returns
    -------
    (size, size, 3) float64
        ``[j, i]`` for s = (i + 0.5)/size, t = (j + 0.5)/size (row 0 is t = 0).
    """
    size = integer("size", size, 1)
    c = _texel_centres(size)
    nx, ny = np.meshgrid(c, c)
    nz = np.sqrt(np.maximum(1.0 - nx * nx - ny * ny, 0.0))
    directions = _reflect(VIEW_RAY, np.stack([nx, ny, nz], axis=-1))
    directions[nx * nx + ny * ny > 1.0] = VIEW_RAY
    return directions


def _sphere_texture(image: np.ndarray) -> Texture2D:
    return Texture2D(image, wrap_s=gl.CLAMP_TO_EDGE, wrap_t=gl.CLAMP_TO_EDGE)


def cube_to_sphere_map(cube: CubeMap, size: int, basis=None) -> Texture2D:
    """Project a cube map's images onto the sphere: a ``size`` x ``size`` sphere map.

    Each texel is ``cube.sample`` of :func:`sphere_map_directions`, taken out of the sphere
    map's basis: ``basis`` is the (3, 3) matrix with rows (h, u, f) (slide 1c: right,
    up, and f from the sphere toward the viewer the map is made for; GL's view matrix's
    upper 3x3), so a map direction d stands for the cube direction B^T d. The default,
    the identity, is the map for a viewer on +z. Texels outside the unit disk hold the
    cube's colour along B^T (0, 0, -1) (see there).

    Parameters
    ----------
    cube : CubeMap
    size : int
        The sphere map's side in texels.
    basis : (3, 3) float array, optional
        Rows h, u, f of the viewer the map is made for; None is the identity.

    Returns
    -------
    Texture2D
        RGBA, CLAMP_TO_EDGE, LINEAR; row 0 is t = 0 (the bottom of the ball: show the
        image flipped, ``[::-1]``, to see it upright).
    """
    if not isinstance(cube, CubeMap):
        raise TypeError(f"cube: expected a CubeMap, got {type(cube).__name__}")
    directions = sphere_map_directions(size).reshape(-1, 3)
    if basis is not None:
        directions = directions @ float_array("basis", basis, (3, 3))
    return _sphere_texture(cube.sample(directions).reshape(size, size, 4))


def sphere_map_by_ray_tracing(environment_lookup: Callable[[np.ndarray], np.ndarray],
                              size: int, samples: int = 1) -> Texture2D:
    """A sphere map made the lecture's other way: ray trace a mirror ball.

    The unit sphere at the origin is seen orthographically along -z: per ray, origin
    (x, y, 2) over the texel, direction d = (0, 0, -1); where it hits the sphere
    (``|o + t d| = 1``, the nearer root) the normal is the hit point and the ray
    continues as ``reflect(d, n)``; a ray that misses continues along d. Each ray's
    colour is ``environment_lookup(directions (M, 3)) -> (M, 3 or 4)`` (e.g.
    ``cube.sample``); a texel averages ``samples`` x ``samples`` stratified rays.

    Parameters
    ----------
    environment_lookup : callable((M, 3) float64 unit directions) -> (M, 3) or (M, 4) floats
        The colour seen along each reflected (or missing) ray.
    size : int
        The map's side in texels.
    samples : int
        Rays per texel along each axis (>= 1).

    Returns
    -------
    Texture2D
        ``size`` x ``size`` RGBA (alpha 1 if the lookup gives RGB), CLAMP_TO_EDGE,
        LINEAR; row 0 is t = 0.
    """
    if not callable(environment_lookup):
        raise TypeError(f"environment_lookup: expected a callable(directions), "
                        f"got {type(environment_lookup).__name__}")
    size, samples = integer("size", size, 1), integer("samples", samples, 1)
    c = _texel_centres(size, samples)
    x, y = np.meshgrid(c, c)
    origins = np.stack([x, y, np.full_like(x, 2.0)], axis=-1).reshape(-1, 3)
    b = origins @ VIEW_RAY                                   # o.d
    disc = b * b - (np.sum(origins * origins, axis=1) - 1.0)
    hit = disc >= 0.0
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    normals = origins + t[:, None] * VIEW_RAY
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    directions = np.where(hit[:, None], _reflect(VIEW_RAY, normals), VIEW_RAY)
    colors = np.asarray(environment_lookup(directions), dtype=np.float64)
    if colors.ndim != 2 or len(colors) != len(directions) or colors.shape[1] not in (3, 4):
        raise ValueError(f"environment_lookup: must return ({len(directions)}, 3 or 4) "
                         f"colours, got shape {colors.shape}")
    if colors.shape[1] == 3:
        colors = np.concatenate([colors, np.ones((len(colors), 1))], axis=1)
    image = colors.reshape(size, samples, size, samples, 4).mean(axis=(1, 3))
    return _sphere_texture(image.astype(np.float32))


def sphere_map_to_cube(sphere: Texture2D, size: int) -> CubeMap:
    """Resample a sphere map into a cube map of ``size`` x ``size`` faces: each cube texel
    is the sphere map (its own filters) at :func:`sphere_map_coords` of its centre's
    direction. Directions near (0, 0, -1) come from the thin ring at the rim, where one
    texel covers a large solid angle: the cube is blurred there.

    Parameters
    ----------
    sphere : Texture2D
        A sphere map, row 0 at t = 0 (as :func:`~.cube_to_sphere_map` makes it).
    size : int
        The cube's faces' side in texels.

    Returns
    -------
    CubeMap
        Faces (6, size, size, 4) float32, LINEAR filters, not seamless.
    """
    if not isinstance(sphere, Texture2D):
        raise TypeError(f"sphere: expected a Texture2D, got {type(sphere).__name__}")
    directions = cube_texel_directions(size).reshape(-1, 3)
    faces = sphere.sample(_per_direction(sphere_map_coords, directions))
    return CubeMap(faces.reshape(6, size, size, 4).astype(np.float32))


# -- normalization cube map ----------------------------------------------------------
def normalization_cube_map(size: int, quantize: bool = True) -> CubeMap:
    """The normalization cube map of C8E2f_bumpSurf (the lecture's section 2).

    Each texel holds its centre's unit direction v as ``(v + 1)/2`` in RGB (alpha 1),
    so ``expand(texCUBE(normalizeCube, L).xyz) = 2 rgb - 1`` is L normalized, to within
    a texel's angle. With ``quantize`` (default) the values are rounded to multiples of
    1/255, as an RGBA8 texture of the GL twin stores them (each decoded component is
    then within 1/255 of the exact one).

    Parameters
    ----------
    size : int
        The faces' side in texels.
    quantize : bool
        Round the stored values to multiples of 1/255.

    Returns
    -------
    CubeMap
        Faces (6, size, size, 4) float32, LINEAR filters, not seamless.
    """
    directions = cube_texel_directions(size)
    rgb = (directions + 1.0) * 0.5
    if quantize:
        rgb = np.rint(rgb * 255.0) / 255.0
    faces = np.concatenate([rgb, np.ones((*rgb.shape[:-1], 1))], axis=-1)
    return CubeMap(faces.astype(np.float32))
