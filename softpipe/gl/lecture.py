"""The lecture's Cg programs in GLSL 330 core, for the GL twin: the oracle's other half.

Each factory here has the signature of its softpipe twin in :mod:`softpipe.programs` and
returns a :class:`~softpipe.gl.GLSLProgram` of the same variant, written from the Cg
listings (The Cg Tutorial, chapters 7 and 8; LECTURE.md sections 1-3):

| Cg example | factory | variants |
|---|---|---|
| C7E1v/C7E2f_reflection | :func:`reflection_program` | environment, per_fragment, vertex_indices |
| C7E3v/C7E4f_refraction | :func:`refraction_program` | formula |
| C7E5v/C7E6f_dispersion | :func:`dispersion_program` | fresnel, per_fragment |
| C8E1v_bumpWall/C8E2f_bumpSurf | :func:`bump_program` | normalize, specular |
| (a textured surface) | :data:`DECAL` | |

Uniforms and textures have the Cg (and softpipe) names: modelToWorld, eyePositionW,
reflectivity, etaRatio, transmittance, smallAngleC, fresnelBias, fresnelScale,
fresnelPower, lightPosition, eyePosition, ambient, diffuseColor, specularColor,
shininess, sphereMapBasis; decalMap, environmentMap, normalMap, normalizeCube. The
environment maps (and the normalization cube map) are read at level 0,
``textureLod(..., 0.0)`` as Cg's texCUBE of a map without mipmaps; the decal and the
normal map with ``texture()`` (implicit derivatives). Lat-long and sphere-map
coordinates follow softpipe's conventions (:mod:`softpipe.textures.latlong`,
:mod:`softpipe.textures.spheremap`).

Every shader is put together from the GLSL pieces below (:data:`CG_LIBRARY`, the shared
world-space vertex lines, the environment lookups) and ``#define`` switches, one per
variant parameter; see docs/glsl.md for using them as the oracle of your own GLSL.
Where GL leaves a result undefined the pieces say what they do: ``pow`` of a base that
rounds below 0 gets 0 as its base (as softpipe), the slide's sqrt of a negative radicand
is not taken (T = 0, as Cg), and the cube lookup of Cg's T = 0 under total internal
reflection is left undefined, as GL leaves it.
"""

from __future__ import annotations

from ..programs.bump import NORMALIZATIONS
from ..programs.dispersion import FRESNEL
from ..programs.reflection import ENVIRONMENTS
from ..programs.refraction import FORMULAS
from .program import GLSLProgram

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

_WORLD_VERTEX = """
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

_ENVIRONMENT = """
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

_DECAL_LERP = """
uniform sampler2D decalMap;
out vec4 fragColor;
// C7E2f / C7E4f: lerp(tex2D(decalMap, texCoord), other, amount)
vec4 decalLerp(vec4 other, float amount) { return mix(texture(decalMap, texCoord), other, amount); }
"""

_REFLECTION_VARYINGS = """
VARYING vec2 texCoord;
#if defined(PER_FRAGMENT)
VARYING vec3 I;
VARYING vec3 N;
#elif defined(VERTEX_INDICES)
VARYING vec2 envCoord;
#else
VARYING vec3 R;
#endif
"""

_REFLECTION_VERTEX = """
#ifdef ENV_SPHEREMAP
uniform mat3 sphereMapBasis;                          // rows h, u, f (slide 1c)
#endif
void main() {                                         // C7E1v_reflection
    vec3 n, incident;
    worldSpace(n, incident);
    texCoord = texcoord;
#ifdef ENV_SPHEREMAP
    incident = sphereMapBasis * incident;             // into sphere-map space: e', n'
    n = sphereMapBasis * n;
#endif
#if defined(PER_FRAGMENT)
    I = incident;
    N = n;
#elif defined(VERTEX_INDICES) && defined(ENV_LATLONG)
    envCoord = latlongCoords(cgReflect(incident, n));
#elif defined(VERTEX_INDICES)
    envCoord = sphereMapCoords(cgReflect(incident, n));
#else
    R = cgReflect(incident, n);
#endif
}
"""

_REFLECTION_FRAGMENT = """
uniform float reflectivity;
void main() {                                         // C7E2f_reflection
#if defined(PER_FRAGMENT)
    vec4 reflectedColor = environment(cgReflect(I, normalize(N)));
#elif defined(VERTEX_INDICES)
    vec4 reflectedColor = textureLod(environmentMap, envCoord, 0.0);
#else
    vec4 reflectedColor = environment(R);
#endif
    fragColor = decalLerp(reflectedColor, reflectivity);
}
"""

_REFRACTION_VERTEX = """
#if defined(SMALL_ANGLE)
uniform float smallAngleC;
#define REFRACT(i, n) smallAngleRefract(i, n, smallAngleC)
#elif defined(SLIDE)
uniform float etaRatio;
#define REFRACT(i, n) slideRefract(i, n, etaRatio)
#else
uniform float etaRatio;
#define REFRACT(i, n) cgRefract(i, n, etaRatio)
#endif
void main() {                                         // C7E3v_refraction
    vec3 n, incident;
    worldSpace(n, incident);
    texCoord = texcoord;
    T = REFRACT(normalize(incident), n);
}
"""

_REFRACTION_VARYINGS = """
VARYING vec2 texCoord;
VARYING vec3 T;
"""

_REFRACTION_FRAGMENT = """
uniform float transmittance;
void main() {                                         // C7E4f_refraction
    fragColor = decalLerp(environment(T), transmittance);
}
"""

_FRESNEL = """
uniform vec3 etaRatio;
uniform float fresnelBias;
uniform float fresnelScale;
uniform float fresnelPower;
float reflectionCoefficient(vec3 i, vec3 n) {
#if defined(FRESNEL_EXACT)
    return fresnelExact(i, n, etaRatio.y);
#elif defined(FRESNEL_CLAMPED)
    return clamp(fresnelEmpirical(i, n, fresnelBias, fresnelScale, fresnelPower), 0.0, 1.0);
#else
    return fresnelEmpirical(i, n, fresnelBias, fresnelScale, fresnelPower);
#endif
}
"""

_DISPERSION_VARYINGS = """
#ifdef PER_FRAGMENT
VARYING vec3 I;
VARYING vec3 N;
#else
VARYING vec3 R;
VARYING vec3 TRed;
VARYING vec3 TGreen;
VARYING vec3 TBlue;
VARYING float reflectionFactor;
#endif
"""

_DISPERSION_VERTEX = """
void main() {                                         // C7E5v_dispersion
    vec3 n, incident;
    worldSpace(n, incident);
#ifdef PER_FRAGMENT
    I = incident;
    N = n;
#else
    R = cgReflect(incident, n);
    vec3 i = normalize(incident);
    TRed = cgRefract(i, n, etaRatio.x);
    TGreen = cgRefract(i, n, etaRatio.y);
    TBlue = cgRefract(i, n, etaRatio.z);
    reflectionFactor = reflectionCoefficient(i, n);
#endif
}
"""

_DISPERSION_FRAGMENT = """
out vec4 fragColor;
vec4 dispersed(vec3 r, vec3 tRed, vec3 tGreen, vec3 tBlue, float factor) {   // C7E6f
    vec4 reflectedColor = environment(r);
    vec4 refractedColor = vec4(environment(tRed).r, environment(tGreen).g,
                               environment(tBlue).b, 1.0);
    return mix(refractedColor, reflectedColor, factor);
}
void main() {
#ifdef PER_FRAGMENT
    vec3 n = normalize(N);
    vec3 i = normalize(I);
    fragColor = dispersed(cgReflect(I, n), cgRefract(i, n, etaRatio.x),
                          cgRefract(i, n, etaRatio.y), cgRefract(i, n, etaRatio.z),
                          reflectionCoefficient(i, n));
#else
    fragColor = dispersed(R, TRed, TGreen, TBlue, reflectionFactor);
#endif
}
"""

_BUMP_VARYINGS = """
VARYING vec2 normalMapTexCoord;
VARYING vec3 lightDirection;
#ifdef SPECULAR
VARYING vec3 halfAngle;
#endif
"""

_BUMP_VERTEX = """
in vec4 position;
in vec2 texcoord;
uniform mat4 modelViewProj;
uniform vec3 lightPosition;                           // object space
#ifdef SPECULAR
uniform vec3 eyePosition;                             // object space
#endif
void main() {                                         // C8E1v_bumpWall
    gl_Position = modelViewProj * position;
    normalMapTexCoord = texcoord;
    lightDirection = lightPosition - position.xyz;
#ifdef SPECULAR
    halfAngle = normalize(normalize(lightDirection) + normalize(eyePosition - position.xyz));
#endif
}
"""

_BUMP_FRAGMENT = """
uniform sampler2D normalMap;
out vec4 fragColor;
vec3 expand(vec3 v) { return (v - 0.5) * 2.0; }
#ifdef NORMALIZE_CUBE
uniform samplerCube normalizeCube;
vec3 unitVector(vec3 v) { return expand(textureLod(normalizeCube, v, 0.0).xyz); }
#else
vec3 unitVector(vec3 v) { return normalize(v); }
#endif
#ifdef SPECULAR
uniform float ambient;
uniform vec3 diffuseColor;
uniform vec3 specularColor;
uniform float shininess;
#endif
void main() {                                         // C8E2f_bumpSurf
    vec3 normal = expand(texture(normalMap, normalMapTexCoord).xyz);
    vec3 light = unitVector(lightDirection);
#ifdef SPECULAR
    float diffuse = max(dot(normal, light), 0.0);
    float specular = diffuse > 0.0 ? pow(max(dot(normal, unitVector(halfAngle)), 0.0),
                                         shininess) : 0.0;
    fragColor = vec4(diffuseColor * (ambient + diffuse) + specularColor * specular, 1.0);
#else
    fragColor = vec4(dot(normal, light));
#endif
}
"""

_DECAL_VARYINGS = """
VARYING vec2 texCoord;
"""

_DECAL_VERTEX = """
in vec4 position;
in vec2 texcoord;
uniform mat4 modelViewProj;
void main() {
    gl_Position = modelViewProj * position;
    texCoord = texcoord;
}
"""

_DECAL_FRAGMENT = """
uniform sampler2D decalMap;
out vec4 fragColor;
void main() { fragColor = texture(decalMap, texCoord); }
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


def _choice(name: str, value: str, options) -> str:
    if value not in options:
        raise ValueError(f"{name}: expected one of {tuple(options)}, got {value!r}")
    return value


def reflection_program(environment: str = "cube", per_fragment: bool = False,
                       vertex_indices: bool = False) -> GLSLProgram:
    """C7E1v_reflection/C7E2f_reflection in GLSL, the variants of
    :func:`softpipe.programs.reflection_program`: ``environment`` "cube" (texCUBE),
    "latlong" (Blinn & Newell) or "spheremap" (I and N taken into ``sphereMapBasis``);
    R per vertex (Cg) or ``per_fragment``; ``vertex_indices`` interpolates the lat-long
    or sphere map's (u, v) computed per vertex (slide 1a's warning)."""
    _choice("environment", environment, ENVIRONMENTS)
    if vertex_indices and (environment == "cube" or per_fragment):
        raise ValueError("vertex_indices: only for a lat-long or sphere map with R per vertex "
                         "(per_fragment=False)")
    defines = (f"ENV_{environment.upper()}",)
    defines += ("PER_FRAGMENT",) if per_fragment else ()
    defines += ("VERTEX_INDICES",) if vertex_indices else ()
    return shaders(defines, _REFLECTION_VARYINGS, (CG_LIBRARY, _WORLD_VERTEX, _REFLECTION_VERTEX),
                   (CG_LIBRARY, _ENVIRONMENT, _DECAL_LERP, _REFLECTION_FRAGMENT))


def refraction_program(formula: str = "cg") -> GLSLProgram:
    """C7E3v_refraction/C7E4f_refraction in GLSL with T by ``formula``: "cg" (Cg's
    refract, ``T * (cosT2 > 0)``), "slide" (t = r i + (w - k) n) or "small_angle"
    (t = normalize(-c n + i), uniform ``smallAngleC``), as
    :func:`softpipe.programs.refraction_program`."""
    defines = {"cg": (), "slide": ("SLIDE",), "small_angle": ("SMALL_ANGLE",)}[
        _choice("formula", formula, FORMULAS)]
    return shaders((*defines, "ENV_CUBE"), _REFRACTION_VARYINGS,
                   (CG_LIBRARY, _WORLD_VERTEX, _REFRACTION_VERTEX),
                   (CG_LIBRARY, _ENVIRONMENT, _DECAL_LERP, _REFRACTION_FRAGMENT))


def dispersion_program(fresnel: str = "empirical", per_fragment: bool = False) -> GLSLProgram:
    """C7E5v_dispersion/C7E6f_dispersion in GLSL with the reflection factor ``fresnel``
    ("empirical", Cg's unclamped; "clamped", the slide's; "exact", the Fresnel equations
    with etaRatio.y) per vertex, or everything ``per_fragment`` (empirical), as
    :func:`softpipe.programs.dispersion_program`."""
    _choice("fresnel", fresnel, FRESNEL)
    if per_fragment and fresnel != "empirical":
        raise ValueError("fresnel: the per-fragment variant uses the empirical factor")
    defines = ("ENV_CUBE", f"FRESNEL_{fresnel.upper()}")
    defines += ("PER_FRAGMENT",) if per_fragment else ()
    return shaders(defines, _DISPERSION_VARYINGS,
                   (CG_LIBRARY, _WORLD_VERTEX, _FRESNEL, _DISPERSION_VERTEX),
                   (CG_LIBRARY, _ENVIRONMENT, _FRESNEL, _DISPERSION_FRAGMENT))


def bump_program(normalize: str = "cube", specular: bool = False) -> GLSLProgram:
    """C8E1v_bumpWall/C8E2f_bumpSurf in GLSL: the light vector normalized by
    ``normalize`` ("cube": the normalization cube map ``normalizeCube``; "exact"), diffuse
    only (Cg) or with ``specular``, as :func:`softpipe.programs.bump_program`."""
    cube = _choice("normalize", normalize, NORMALIZATIONS) == "cube"
    defines = ("NORMALIZE_CUBE",) * cube + ("SPECULAR",) * bool(specular)
    return shaders(defines, _BUMP_VARYINGS, (_BUMP_VERTEX,), (_BUMP_FRAGMENT,))


DECAL = shaders((), _DECAL_VARYINGS, (_DECAL_VERTEX,), (_DECAL_FRAGMENT,))
"""The twin of :data:`softpipe.programs.DECAL`: ``texture(decalMap, texCoord)``, unlit."""

__all__ = ["CG_LIBRARY", "DECAL", "bump_program", "dispersion_program", "glsl",
           "reflection_program", "refraction_program", "shaders"]
