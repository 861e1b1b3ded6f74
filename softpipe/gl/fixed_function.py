"""The fixed-function pipeline of OpenGL 1.x in GLSL 330 core: the GL twin of
``softpipe.programs.fixed_function``.

A core profile has no glLight or glMaterial, so the vertex shader computes the same
per-vertex (Gouraud) lighting equation, line for line as ``lit_colors`` does:

    c = e_m + a_m a_scene + sum_i att_i spot_i (a_m a_i + max(n.L_i, 0) d_m d_i
                                                + [n.L_i > 0] max(n.h_i, 0)^s_m s_m s_i)

with h_i = normalize(L_i + (0, 0, 1)), clamped to [0, 1], alpha the diffuse alpha, in
eye coordinates. The lighting state reaches it as uniforms named after the fields of
:mod:`softpipe.state` (``lighting_uniforms``): ``lighting_<field>`` of Lighting,
``material_<field>`` of Material and ``light_<field>[8]`` of the eight Lights.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from ..programs.glsl import GLSLProgram
from ..state import Light, Lighting, Material

FIXED_FUNCTION_VERTEX = """#version 330 core
const int MAX_LIGHTS = 8;

in vec4 position;
in vec3 normal;
in vec4 color;
out vec4 v_color;

uniform mat4 modelViewProj;
uniform mat4 modelView;
uniform mat3 normalMatrix;

uniform bool lighting_enabled;
uniform bool lighting_color_material;
uniform bool lighting_normalize;
uniform vec4 lighting_model_ambient;

uniform vec4 material_ambient;
uniform vec4 material_diffuse;
uniform vec4 material_specular;
uniform vec4 material_emission;
uniform float material_shininess;

uniform bool light_enabled[MAX_LIGHTS];
uniform vec4 light_ambient[MAX_LIGHTS];
uniform vec4 light_diffuse[MAX_LIGHTS];
uniform vec4 light_specular[MAX_LIGHTS];
uniform vec4 light_position[MAX_LIGHTS];          // eye coordinates
uniform vec3 light_spot_direction[MAX_LIGHTS];    // eye coordinates
uniform float light_spot_exponent[MAX_LIGHTS];
uniform float light_spot_cutoff[MAX_LIGHTS];      // degrees
uniform float light_constant_attenuation[MAX_LIGHTS];
uniform float light_linear_attenuation[MAX_LIGHTS];
uniform float light_quadratic_attenuation[MAX_LIGHTS];

// v / |v|, and the zero vector for the zero vector (softpipe's _unit).
vec3 unit(vec3 v) {
    float len = length(v);
    return len > 0.0 ? v / len : vec3(0.0);
}

// base^exponent for base >= 0 with 0^0 = 1, as NumPy's ** (GLSL's pow(0, 0) is undefined).
float power(float base, float exponent) {
    if (exponent == 0.0) return 1.0;
    return base > 0.0 ? pow(base, exponent) : 0.0;
}

vec4 lit_color(vec4 eye, vec3 n, vec4 vertex_color) {
    vec4 ambient_m = lighting_color_material ? vertex_color : material_ambient;
    vec4 diffuse_m = lighting_color_material ? vertex_color : material_diffuse;
    vec3 rgb = material_emission.rgb + ambient_m.rgb * lighting_model_ambient.rgb;
    vec3 vertex = eye.xyz / eye.w;
    for (int i = 0; i < MAX_LIGHTS; ++i) {
        if (!light_enabled[i]) continue;
        vec3 to_light;
        float attenuation = 1.0;
        if (light_position[i].w == 0.0) {                       // directional light
            to_light = unit(light_position[i].xyz);
        } else {
            vec3 offset = light_position[i].xyz / light_position[i].w - vertex;
            float distance = length(offset);
            to_light = unit(offset);
            attenuation = 1.0 / (light_constant_attenuation[i]
                                 + light_linear_attenuation[i] * distance
                                 + light_quadratic_attenuation[i] * distance * distance);
        }
        float spot = 1.0;
        if (light_spot_cutoff[i] != 180.0) {
            float cos_angle = -dot(to_light, unit(light_spot_direction[i]));
            spot = cos_angle >= cos(radians(light_spot_cutoff[i]))
                 ? power(max(cos_angle, 0.0), light_spot_exponent[i]) : 0.0;
        }
        float n_dot_l = dot(n, to_light);
        vec3 half_vector = unit(to_light + vec3(0.0, 0.0, 1.0));
        float n_dot_h = max(dot(n, half_vector), 0.0);
        float specular = n_dot_l > 0.0 ? power(n_dot_h, material_shininess) : 0.0;
        vec3 term = ambient_m.rgb * light_ambient[i].rgb
                  + max(n_dot_l, 0.0) * diffuse_m.rgb * light_diffuse[i].rgb
                  + specular * material_specular.rgb * light_specular[i].rgb;
        rgb += attenuation * spot * term;
    }
    return clamp(vec4(rgb, diffuse_m.a), 0.0, 1.0);
}

void main() {
    v_color = color;
    if (lighting_enabled) {
        vec3 n = normalMatrix * normal;
        if (lighting_normalize) n = unit(n);
        v_color = lit_color(modelView * position, n, color);
    }
    gl_Position = modelViewProj * position;
}
"""

FIXED_FUNCTION_FRAGMENT = """#version 330 core
in vec4 v_color;
out vec4 frag_color;

void main() {
    frag_color = v_color;                 // smooth (Gouraud) shading
}
"""

FIXED_FUNCTION_GLSL = GLSLProgram(FIXED_FUNCTION_VERTEX, FIXED_FUNCTION_FRAGMENT)
"""What ``draw`` runs on the GL device (:class:`softpipe.gl.GLDevice`) when no program
is given."""


def lighting_uniforms(lighting: Lighting) -> dict[str, object]:
    """The lighting state as the uniforms of :data:`FIXED_FUNCTION_VERTEX`."""
    values: dict[str, object] = {
        f"lighting_{f.name}": getattr(lighting, f.name)
        for f in fields(Lighting) if f.name not in ("lights", "material")}
    values.update({f"material_{f.name}": getattr(lighting.material, f.name)
                   for f in fields(Material)})
    values.update({f"light_{f.name}": np.array([getattr(li, f.name) for li in lighting.lights])
                   for f in fields(Light)})
    return values


def fixed_function_attributes(attributes: dict[str, np.ndarray],
                              current_color: np.ndarray) -> dict[str, np.ndarray]:
    """The mesh's attributes with GL's current values where the mesh has none: the
    normal (0, 0, 1) and the current colour (what ``fixed_function_vertex`` uses)."""
    n = len(attributes["position"])
    defaults = {"normal": np.array([0.0, 0.0, 1.0]), "color": current_color}
    return {**{name: np.broadcast_to(value, (n, len(value))) for name, value in defaults.items()},
            **attributes}
