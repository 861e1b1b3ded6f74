"""Scenes and helpers shared by the GL twin's tests."""

from __future__ import annotations

import numpy as np

import softpipe as sp
from softpipe.gl import GLContext, GLSLProgram


def both(width: int, height: int, **kwargs) -> tuple[sp.Context, GLContext]:
    """A softpipe Context and a GLContext of the same size, to run the same calls on."""
    return sp.Context(width, height, **kwargs), GLContext(width, height, **kwargs)


def quad(x0: float, y0: float, x1: float, y1: float, z: float = 0.0, **fields) -> sp.Mesh:
    """A counter-clockwise rectangle at depth z (NDC with identity matrices)."""
    positions = np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], dtype=float)
    return sp.Mesh(positions, np.array([[0, 1, 2], [0, 2, 3]]), **fields)


FULL_SCREEN = quad(-1.0, -1.0, 1.0, 1.0)
ALL_BUFFERS = sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT | sp.STENCIL_BUFFER_BIT

DECAL_GLSL = GLSLProgram("""#version 330 core
in vec4 position;
in vec2 texcoord;
uniform mat4 modelViewProj;
out vec2 texCoord;
void main() { gl_Position = modelViewProj * position; texCoord = texcoord; }
""", """#version 330 core
uniform sampler2D decalMap;
in vec2 texCoord;
out vec4 frag_color;
void main() { frag_color = texture(decalMap, texCoord); }
""")
"""softpipe.programs.DECAL in GLSL: tex2D(decalMap, texCoord), the texture's own filters."""
