"""Textures and samplers for fragment programs: 2D textures, cube maps, lat-long and
sphere maps, the conversions between them and loaders (GL 4.6 chapter 8; the lecture's
section 1). Texture objects and samplers only: maps *rendered* by the pipeline are in
:mod:`softpipe.lecture`. See docs/textures.md.

A texture object (:class:`Texture2D`, :class:`CubeMap`) holds its texels once, as
float32 RGBA, and the GL sampler state; ``Context.draw(..., textures={"env": cube})``
hands its :meth:`~Texture2D.sampler` tuple to the fragment program, which samples it
with the Numba functions here::

    @sp.fragment_program(varyings={"r": 3}, textures=("env",))
    def mirror(r, env):
        return texture_cube(env, r[0], r[1], r[2])
"""

from .cube import CubeMap
from .envmaps import (
    cube_texel_directions,
    cube_to_latlong,
    cube_to_sphere_map,
    latlong_directions,
    latlong_to_cube,
    normalization_cube_map,
    sphere_map_by_ray_tracing,
    sphere_map_directions,
    sphere_map_to_cube,
)
from .latlong import latlong_coords, texture_latlong
from .sampling import (
    cube_direction,
    cube_face,
    texture_2d,
    texture_2d_lod,
    texture_cube,
    texture_cube_lod,
)
from .sources import (
    checker_decal,
    cube_to_cross,
    load_cross,
    load_cube_map,
    load_decal,
    load_latlong,
)
from .spheremap import sphere_map_coords, sphere_map_normal, texture_sphere_map
from .texture import Texture2D, latlong_texture

__all__ = ["CubeMap", "Texture2D", "checker_decal", "cube_direction", "cube_face",
           "cube_texel_directions", "cube_to_cross", "cube_to_latlong", "cube_to_sphere_map",
           "latlong_coords", "latlong_directions", "latlong_texture", "latlong_to_cube",
           "load_cross", "load_cube_map", "load_decal", "load_latlong",
           "normalization_cube_map", "sphere_map_by_ray_tracing", "sphere_map_coords",
           "sphere_map_directions", "sphere_map_normal", "sphere_map_to_cube", "texture_2d",
           "texture_2d_lod", "texture_cube", "texture_cube_lod", "texture_latlong",
           "texture_sphere_map"]
