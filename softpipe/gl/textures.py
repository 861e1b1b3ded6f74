"""The twin's textures: softpipe's Texture2D and CubeMap uploaded to GL for one draw.

Each texture becomes a GL_RGBA32F texture holding exactly softpipe's float32 texels,
every mip level uploaded explicitly with glTexImage2D (GL never generates them), so
both sample the same chain; row 0 goes first, so it is t = 0 in both. All sampler state
is set with raw calls right before the draw (the twin's rule): filters, wrap modes
(cube maps: CLAMP_TO_EDGE on s, t and r), base and max level, the LOD range at GL's
default, GL_TEXTURE_LOD_BIAS the texture's ``lod_bias`` (glTexParameterf: float32, which
moves a bias by at most 2^-25 relative), no sampler object, and
GL_TEXTURE_CUBE_MAP_SEAMLESS on exactly when a cube map of the draw asks for it (it is
global state, so all cube maps of one draw must agree). The GL textures are deleted
after the draw.
"""

from __future__ import annotations

import ctypes
from collections.abc import Mapping

import numpy as np

from ..textures import CubeMap, Texture2D
from . import calls

_SAMPLER_TYPES = {calls.SAMPLER_2D: Texture2D, calls.SAMPLER_CUBE: CubeMap}


def sampler_uniforms(program) -> dict[str, int]:
    """The moderngl ``program``'s sampler uniforms: name -> GL type (2D or cube)."""
    import moderngl

    return {name: program[name].gl_type for name in program
            if isinstance(program[name], moderngl.Uniform)
            and program[name].gl_type in _SAMPLER_TYPES}


def check_textures(program, textures: Mapping | None) -> dict:
    """The textures for the program's sampler uniforms, by name, checked: each a
    Texture2D for a sampler2D and a CubeMap for a samplerCube, one for every sampler."""
    textures = {} if textures is None else textures
    if not isinstance(textures, Mapping):
        raise TypeError(f"textures: expected a mapping of names to textures, "
                        f"got {type(textures).__name__}")
    chosen = {}
    for name, gl_type in sampler_uniforms(program).items():
        if name not in textures:
            raise ValueError(f"textures: the GLSL program needs {name!r}")
        wanted = _SAMPLER_TYPES[gl_type]
        if not isinstance(textures[name], wanted):
            raise TypeError(f"textures[{name!r}]: the GLSL sampler takes a softpipe.textures."
                            f"{wanted.__name__}, got {type(textures[name]).__name__}")
        chosen[name] = textures[name]
    seamless = {t.seamless for t in chosen.values() if isinstance(t, CubeMap)}
    if len(seamless) > 1:
        raise ValueError("textures: GL_TEXTURE_CUBE_MAP_SEAMLESS is global state, so the "
                         "cube maps of one draw must all be seamless or all not")
    return chosen


def bind_textures(g: calls.GLFunctions, program, textures: Mapping) -> list[int]:
    """Upload ``textures`` (from :func:`check_textures`) to texture units 0, 1, ..., point
    the sampler uniforms at them and set all sampler state; returns the GL names, for
    :func:`delete_textures`."""
    names = (ctypes.c_uint * max(1, len(textures)))()
    g.glGenTextures(len(textures), names)
    g.glBindBuffer(calls.PIXEL_UNPACK_BUFFER, 0)
    g.glPixelStorei(calls.UNPACK_ALIGNMENT, 1)
    for pname in (calls.UNPACK_ROW_LENGTH, calls.UNPACK_SKIP_ROWS, calls.UNPACK_SKIP_PIXELS,
                  calls.UNPACK_IMAGE_HEIGHT, calls.UNPACK_SKIP_IMAGES):
        g.glPixelStorei(pname, 0)
    seamless = False
    for unit, (uniform, texture) in enumerate(textures.items()):
        cube = isinstance(texture, CubeMap)
        target = calls.TEXTURE_CUBE_MAP if cube else calls.TEXTURE_2D
        g.glActiveTexture(calls.TEXTURE0 + unit)
        g.glBindSampler(unit, 0)
        g.glBindTexture(target, names[unit])
        levels = texture.levels if cube else [level[None] for level in texture.levels]
        for k, level in enumerate(levels):
            for face, image in enumerate(level):
                image = np.ascontiguousarray(image, dtype=np.float32)
                g.glTexImage2D(calls.TEXTURE_CUBE_MAP_POSITIVE_X + face if cube else target,
                               k, calls.RGBA32F, image.shape[1], image.shape[0], 0, calls.RGBA,
                               calls.FLOAT, image.ctypes.data_as(ctypes.c_void_p))
        wraps: tuple[tuple[int, int], ...] = ((calls.TEXTURE_WRAP_S, texture.wrap_s),
                                              (calls.TEXTURE_WRAP_T, texture.wrap_t))
        if cube:
            wraps += ((calls.TEXTURE_WRAP_R, texture.wrap_t),)
            seamless = texture.seamless
        for pname, value in ((calls.TEXTURE_MIN_FILTER, texture.min_filter),
                             (calls.TEXTURE_MAG_FILTER, texture.mag_filter),
                             (calls.TEXTURE_BASE_LEVEL, 0),
                             (calls.TEXTURE_MAX_LEVEL, len(levels) - 1), *wraps):
            g.glTexParameteri(target, pname, value)
        for pname, value in ((calls.TEXTURE_MIN_LOD, -1000.0), (calls.TEXTURE_MAX_LOD, 1000.0),
                             (calls.TEXTURE_LOD_BIAS, texture.lod_bias)):
            g.glTexParameterf(target, pname, value)
        program[uniform].value = unit
    (g.glEnable if seamless else g.glDisable)(calls.TEXTURE_CUBE_MAP_SEAMLESS)
    g.glActiveTexture(calls.TEXTURE0)
    g.check("texture upload")
    return list(names[:len(textures)])


def delete_textures(g: calls.GLFunctions, names: list[int]) -> None:
    """glDeleteTextures of the names :func:`bind_textures` made."""
    if names:
        g.glDeleteTextures(len(names), (ctypes.c_uint * len(names))(*names))
