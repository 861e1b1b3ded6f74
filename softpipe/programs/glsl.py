"""The GLSL half of the lecture's programs: GLSL 330 core twins of the Cg listings, for
the GL device (:class:`softpipe.gl.GLDevice`) and for checking your own shaders.

Each program module (:mod:`.reflection`, :mod:`.refraction`, :mod:`.dispersion`,
:mod:`.bump`, :mod:`.decal`) writes its GLSL beside its Numba code, and its factory
returns one :class:`~softpipe.programs.Program` carrying both halves (``program.glsl``).
The shaders are put together from the pieces here (:data:`CG_LIBRARY`, the world-space
vertex lines, the environment lookups) and ``#define`` switches, one per variant
parameter. Uniforms and textures have the Cg (and softpipe) names.

The environment maps (and the normalization cube map) are read at level 0,
``textureLod(..., 0.0)``, as Cg's texCUBE of a map without mipmaps; the decal and the
normal map with ``texture()`` (implicit derivatives). Where GL leaves a result undefined
the pieces say what they do: ``pow`` of a base that rounds below 0 gets 0 as its base
(as softpipe), the slide's sqrt of a negative radicand is not taken (T = 0, as Cg), and
the cube lookup of Cg's T = 0 under total internal reflection is left undefined, as GL
leaves it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class GLSLProgram:
    """A GLSL 330 core vertex shader and fragment shader. Its vertex shader reads the mesh
    attributes under the names ``Mesh.attributes`` gives them (``position`` vec4,
    ``normal`` vec3, ``texcoord`` vec2, ``color`` vec4); its uniforms are set by name
    (:mod:`softpipe.gl.program`).

    Parameters
    ----------
    vertex_source, fragment_source : str
        The two shaders' full source text, ``#version`` line included (not empty).
    """

    vertex_source: str
    fragment_source: str

    def __post_init__(self):
        for name in ("vertex_source", "fragment_source"):
            if not isinstance(getattr(self, name), str) or not getattr(self, name).strip():
                raise TypeError(f"{name}: expected GLSL source text")


CG_LIBRARY = """
// Cg's standard library as the lecture uses it (The Cg Tutorial, appendix E).
vec3 cgReflect(vec3 I, vec3 N) {                      // slide 1b
    return I - 2.0 * dot(N, I) * N;
}
vec3 cgRefract(vec3 I, vec3 N, float etaRatio) {      // slide 3b, Cg's refract
    float cosI = dot(-I, N);
    float cosT2 = 1.0 - etaRatio * etaRatio * (1.0 - cosI * cosI);
    vec3 T = etaRatio * I + ((etaRatio * cosI) - sqrt(abs(cosT2))) * N;
    return T * vec3(cosT2 > 0.0);
}
vec3 slideRefract(vec3 i, vec3 n, float r) {          // slide 3b: t = r i + (w - k) n
    float w = -dot(i, n) * r;
    float radicand = 1.0 + (w - r) * (w + r);
    float k = sqrt(max(radicand, 0.0));               // no sqrt of a negative number
    return radicand > 0.0 ? r * i + (w - k) * n : vec3(0.0);
}
vec3 smallAngleRefract(vec3 i, vec3 n, float c) {     // slide 3b: t = -c n + i, normalized
    return normalize(i - c * n);
}
float fresnelEmpirical(vec3 I, vec3 N, float bias, float scale, float power) {  // slide 3c
    return bias + scale * pow(max(1.0 + dot(I, N), 0.0), power);  // pow(x < 0) undefined
}
float fresnelExact(vec3 I, vec3 N, float eta) {       // unpolarized dielectric, eta = n1/n2
    float cosI = min(abs(dot(I, N)), 1.0);
    float cosT2 = 1.0 - eta * eta * (1.0 - cosI * cosI);
    if (!(cosT2 > 0.0)) return 1.0;                   // total internal reflection
    float cosT = sqrt(cosT2);
    float rs = (eta * cosI - cosT) / (eta * cosI + cosT);
    float rp = (eta * cosT - cosI) / (eta * cosT + cosI);
    return 0.5 * (rs * rs + rp * rp);
}
const float PI = 3.14159265358979;
vec2 latlongCoords(vec3 r) {                          // slide 1a, softpipe.textures.latlong
    r = normalize(r);
    float u = atan(r.y, r.x) / (2.0 * PI);
    if (u < 0.0) u += 1.0;
    if (u >= 1.0) u = 0.0;
    return vec2(u, acos(clamp(-r.z, -1.0, 1.0)) / PI);
}
vec2 sphereMapCoords(vec3 r) {                        // slide 1c, GL_SPHERE_MAP
    r = normalize(r);
    float m = 2.0 * sqrt(r.x * r.x + r.y * r.y + (r.z + 1.0) * (r.z + 1.0));
    return m == 0.0 ? vec2(1.0, 0.5) : r.xy / m + 0.5;
}
"""
"""GLSL of Cg's reflect and refract, the slide's two other refraction formulas, the
Fresnel factors and the lat-long and sphere-map coordinates: paste it into your own
shaders to share the oracle's definitions."""

WORLD_VERTEX = """
in vec4 position;
in vec3 normal;
in vec2 texcoord;
uniform mat4 modelViewProj;
uniform mat4 modelToWorld;
uniform vec3 eyePositionW;
// The lines C7E1v, C7E3v and C7E5v share: oPosition, the world normal and I.
void worldSpace(out vec3 n, out vec3 incident) {
    gl_Position = modelViewProj * position;
    vec3 positionW = (modelToWorld * position).xyz;
    n = normalize(mat3(modelToWorld) * normal);
    incident = positionW - eyePositionW;
}
"""

ENVIRONMENT = """
#if defined(ENV_CUBE)
uniform samplerCube environmentMap;
vec4 environment(vec3 r) { return textureLod(environmentMap, r, 0.0); }
#elif defined(ENV_LATLONG)
uniform sampler2D environmentMap;
vec4 environment(vec3 r) { return textureLod(environmentMap, latlongCoords(r), 0.0); }
#else
uniform sampler2D environmentMap;
vec4 environment(vec3 r) { return textureLod(environmentMap, sphereMapCoords(r), 0.0); }
#endif
"""

DECAL_LERP = """
uniform sampler2D decalMap;
out vec4 fragColor;
// C7E2f / C7E4f: lerp(tex2D(decalMap, texCoord), other, amount)
vec4 decalLerp(vec4 other, float amount) { return mix(texture(decalMap, texCoord), other, amount); }
"""


def glsl(defines: tuple[str, ...], *pieces: str) -> str:
    """One GLSL 330 core shader: the version line, ``#define`` each of ``defines`` (a
    name, or "NAME value"), then the ``pieces`` in order."""
    lines = ["#version 330 core", *(f"#define {name}" for name in defines)]
    return "\n".join(lines + [piece.strip("\n") for piece in pieces]) + "\n"


def shaders(defines: tuple[str, ...], varyings: str, vertex: tuple[str, ...],
            fragment: tuple[str, ...]) -> GLSLProgram:
    """A vertex and a fragment shader with the same ``defines`` and one declaration of
    their ``varyings``, written with the qualifier ``VARYING`` (out in the vertex shader,
    in in the fragment shader), before the ``vertex`` and ``fragment`` pieces."""
    return GLSLProgram(glsl((*defines, "VARYING out"), varyings, *vertex),
                       glsl((*defines, "VARYING in"), varyings, *fragment))
