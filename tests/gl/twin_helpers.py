"""Scenes and helpers shared by the GL twin's tests (those all tests share, quad() and
the like, are in tests/conftest.py)."""

from __future__ import annotations

import softpipe as sp
from softpipe.gl import GLContext, GLSLProgram


def both(width: int, height: int, **kwargs) -> tuple[sp.Context, GLContext]:
    """A softpipe Context and a GLContext of the same size, to run the same calls on."""
    return sp.Context(width, height, **kwargs), GLContext(width, height, **kwargs)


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
