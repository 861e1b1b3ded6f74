"""Baking: shade a static surface once into a colour texture and draw that (the lecture's
section 2, "for static scenes with no specular and fixed lights, shade once").

:func:`bake` draws the mesh in its texture space: each vertex goes to clip position
``(2 s - 1, 2 t - 1, 0, 1)`` while the program computes everything else as usual, so
pixel (i, j) of a ``size`` x ``size`` HDR framebuffer is the surface shaded at texel
(i, j)'s centre. Read back bottom row first, that is a texture with row 0 at t = 0; draw it
with :data:`softpipe.programs.DECAL`. The texture coordinates must not overlap
(each texel shades one surface point); the baked result is right only while the light
and the surface stay where they were (a view-dependent term, such as specular, is baked
for the one eye position it was given).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..constants import COLOR_BUFFER_BIT, LINEAR, REPEAT
from ..context import Context
from ..mesh import as_mesh
from ..programs.program import Program, VertexOutput
from ..textures.texture import Texture2D
from ..validation import integer


def _in_texture_space(vertex_program):
    def vertex(attributes: Mapping[str, np.ndarray], uniforms: Mapping[str, object]):
        shaded = vertex_program(attributes, uniforms)
        st = attributes["texcoord"]
        clip = np.zeros((len(st), 4))
        clip[:, :2] = st * 2.0 - 1.0
        clip[:, 3] = 1.0
        return VertexOutput(clip, shaded.varyings)
    return vertex


def bake(mesh, program: Program, size: int, uniforms: Mapping[str, object] | None = None,
         textures: Mapping[str, object] | None = None, wrap: int = REPEAT) -> Texture2D:
    """``program``'s colours over ``mesh``'s texture space as a ``size`` x ``size``
    texture (module docstring).

    Parameters
    ----------
    mesh : Mesh, trimesh.Trimesh or dict
        Anything :func:`softpipe.as_mesh` takes, with texture coordinates (N, 2) that do
        not overlap.
    program : Program
        Its vertex program runs as usual but for the clip position; its fragment
        program's colours are stored.
    size : int
        The texture's side in texels.
    uniforms, textures : mapping, optional
        As for ``Context.draw``.
    wrap : GL wrap enumerant
        The texture's wrap mode in s and t (default REPEAT).

    Returns
    -------
    Texture2D
        (size, size, 4) float32 texels (HDR: unclamped), row 0 at t = 0, LINEAR filters;
        texels the mesh does not cover hold (0, 0, 0, 1).
    """
    if not isinstance(program, Program):
        raise TypeError(f"program: expected a softpipe.Program, got {type(program).__name__}")
    size = integer("size", size, 1)
    mesh = as_mesh(mesh)
    if mesh.texcoords is None:
        raise ValueError("mesh: baking needs texture coordinates")
    ctx = Context(size, size, hdr=True)
    ctx.clear_color(0.0, 0.0, 0.0, 1.0)
    ctx.clear(COLOR_BUFFER_BIT)
    ctx.draw(mesh, Program(_in_texture_space(program.vertex), program.fragment),
             uniforms=uniforms, textures=textures)
    return Texture2D(ctx.read_pixels_float()[::-1], wrap_s=wrap, wrap_t=wrap,
                     min_filter=LINEAR, mag_filter=LINEAR)
