"""A textured surface, unlit: the program that draws a baked texture (and any decal).

    oPosition = modelViewProj * position;  color = tex2D(decalMap, texCoord)

The texture is sampled with its own filters and the exact derivatives of texCoord
(mipmapping works); the texture's alpha is the fragment's alpha.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..textures.sampling import texture_2d
from .glsl import shaders
from .program import Program, VertexOutput, fragment_program


def textured_vertex(attributes: Mapping[str, np.ndarray],
                    uniforms: Mapping[str, Any]) -> VertexOutput:
    """oPosition and oTexCoord (GL's current texture coordinate (0, 0) if the mesh has none)."""
    position = attributes["position"]
    texcoord = attributes.get("texcoord")
    if texcoord is None:
        texcoord = np.zeros((len(position), 2))
    return VertexOutput(position @ uniforms["modelViewProj"].T,
                        {"texCoord": np.ascontiguousarray(texcoord, dtype=np.float64)})


@fragment_program(varyings={"texCoord": 2}, textures=("decalMap",), derivatives=("texCoord",))
def decal(texCoord, texCoord_dx, texCoord_dy, decalMap):
    """tex2D(decalMap, texCoord)."""
    return texture_2d(decalMap, texCoord[0], texCoord[1], texCoord_dx[0], texCoord_dx[1],
                      texCoord_dy[0], texCoord_dy[1])


# -- the GLSL twin (softpipe.programs.glsl) ----------------------------------

_GLSL_VARYINGS = """
VARYING vec2 texCoord;
"""

_GLSL_VERTEX = """
in vec4 position;
in vec2 texcoord;
uniform mat4 modelViewProj;
void main() {
    gl_Position = modelViewProj * position;
    texCoord = texcoord;
}
"""

_GLSL_FRAGMENT = """
uniform sampler2D decalMap;
out vec4 fragColor;
void main() { fragColor = texture(decalMap, texCoord); }
"""


DECAL = Program(textured_vertex, decal,
                glsl=shaders((), _GLSL_VARYINGS, (_GLSL_VERTEX,), (_GLSL_FRAGMENT,)))
"""Draw a mesh with ``textures={"decalMap": texture}``."""
