// The lecture's reflection program, C7E1v_reflection / C7E2f_reflection (The Cg Tutorial,
// chapter 7), with a cube-map environment, in WGSL: the twin of softpipe's
// reflection_program("cube", per_fragment) and its GLSL twin (docs/glsl.md).
//
//   C7E1v:  R = reflect(I, N),  I = positionW - eyePositionW (not normalized),
//           N = normalize(mat3(modelToWorld) * normal)
//   C7E2f:  color = lerp(tex2D(decalMap, texCoord), texCUBE(environmentMap, R), reflectivity)
//
// Two entry-point pairs: vs_reflection / fs_reflection interpolate the per-vertex R (Cg);
// vs_reflection_per_fragment / fs_reflection_per_fragment interpolate I and N and reflect
// per fragment with N renormalized. The environment is read at level 0 (texCUBE of a map
// without mipmaps), the decal with textureSample (implicit derivatives).
//
// What differs from GL, handled here:
// - WebGPU's clip-space depth is [0, 1] where GL's is [-1, 1], so gl_Position's z
//   becomes (z + w) / 2 (the same window depth, and the same clipping at near and far);
// - WebGPU filters cube maps seamlessly (across face edges, as Vulkan always does), GL
//   only with GL_TEXTURE_CUBE_MAP_SEAMLESS: a map without it (GL's default) is read here
//   as GL reads it, its face and (s, t) chosen by GL 4.6 table 8.19 (cubeFace, ties as
//   llvmpipe and softpipe break them), then that face filtered alone, clamped to its
//   edges (the six faces as a 2D array). The override SEAMLESS reads the cube view.
// Everything else needs no change: NDC y points up in both, WebGPU's texture row 0 is
// v = 0 as GL's first row is t = 0, and the cube face table is GL's (Vulkan 16.5.4).

struct Uniforms {
    modelViewProj: mat4x4<f32>,
    modelToWorld: mat4x4<f32>,
    eyePositionW: vec3<f32>,
    reflectivity: f32,
};

@group(0) @binding(0) var<uniform> u: Uniforms;
@group(0) @binding(1) var decalMap: texture_2d<f32>;
@group(0) @binding(2) var decalSampler: sampler;
@group(0) @binding(3) var environmentFaces: texture_2d_array<f32>;   // layers +X..-Z
@group(0) @binding(4) var environmentSampler: sampler;
@group(0) @binding(5) var environmentMap: texture_cube<f32>;          // the same texels
override SEAMLESS: bool = false;

struct Vertex {
    @location(0) position: vec4<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) texcoord: vec2<f32>,
};

fn cgReflect(I: vec3<f32>, N: vec3<f32>) -> vec3<f32> {   // Cg's reflect, slide 1b
    return I - 2.0 * dot(N, I) * N;
}

struct CubeFace { face: i32, st: vec2<f32> };

fn cubeFace(r: vec3<f32>) -> CubeFace {            // GL 4.6 table 8.19, faces 0..5
    let a = abs(r);
    var face: i32;
    var sc: f32;
    var tc: f32;
    var ma: f32;
    if (a.x > a.y && a.x > a.z) {
        ma = a.x;
        if (r.x < 0.0) { face = 1; sc = r.z; tc = -r.y; } else { face = 0; sc = -r.z; tc = -r.y; }
    } else if (a.y > a.z) {
        ma = a.y;
        if (r.y < 0.0) { face = 3; sc = r.x; tc = -r.z; } else { face = 2; sc = r.x; tc = r.z; }
    } else {
        ma = a.z;
        if (r.z < 0.0) { face = 5; sc = -r.x; tc = -r.y; } else { face = 4; sc = r.x; tc = -r.y; }
    }
    if (ma == 0.0) { return CubeFace(face, vec2<f32>(0.5, 0.5)); }   // the zero vector
    return CubeFace(face, 0.5 * (vec2<f32>(sc, tc) / ma + 1.0));
}

fn environment(r: vec3<f32>) -> vec4<f32> {       // textureLod(environmentMap, r, 0.0)
    if (SEAMLESS) {
        return textureSampleLevel(environmentMap, environmentSampler, r, 0.0);
    }
    let f = cubeFace(r);
    return textureSampleLevel(environmentFaces, environmentSampler, f.st, f.face, 0.0);
}

fn webgpuClip(p: vec4<f32>) -> vec4<f32> {                 // GL clip z in [-w, w] -> [0, w]
    return vec4<f32>(p.x, p.y, 0.5 * (p.z + p.w), p.w);
}

fn worldNormal(v: Vertex) -> vec3<f32> {
    let m = u.modelToWorld;
    return normalize(mat3x3<f32>(m[0].xyz, m[1].xyz, m[2].xyz) * v.normal);
}

fn incident(v: Vertex) -> vec3<f32> {
    return (u.modelToWorld * v.position).xyz - u.eyePositionW;
}

fn decalLerp(texCoord: vec2<f32>, other: vec4<f32>) -> vec4<f32> {
    return mix(textureSample(decalMap, decalSampler, texCoord), other, u.reflectivity);
}

struct PerVertexR {
    @builtin(position) position: vec4<f32>,
    @location(0) texCoord: vec2<f32>,
    @location(1) R: vec3<f32>,
};

@vertex
fn vs_reflection(v: Vertex) -> PerVertexR {                // C7E1v_reflection
    var out: PerVertexR;
    out.position = webgpuClip(u.modelViewProj * v.position);
    out.texCoord = v.texcoord;
    out.R = cgReflect(incident(v), worldNormal(v));
    return out;
}

@fragment
fn fs_reflection(f: PerVertexR) -> @location(0) vec4<f32> {    // C7E2f_reflection
    let reflected = environment(f.R);
    return decalLerp(f.texCoord, reflected);
}

struct PerFragmentR {
    @builtin(position) position: vec4<f32>,
    @location(0) texCoord: vec2<f32>,
    @location(1) I: vec3<f32>,
    @location(2) N: vec3<f32>,
};

@vertex
fn vs_reflection_per_fragment(v: Vertex) -> PerFragmentR {
    var out: PerFragmentR;
    out.position = webgpuClip(u.modelViewProj * v.position);
    out.texCoord = v.texcoord;
    out.I = incident(v);
    out.N = worldNormal(v);
    return out;
}

@fragment
fn fs_reflection_per_fragment(f: PerFragmentR) -> @location(0) vec4<f32> {
    let R = cgReflect(f.I, normalize(f.N));
    let reflected = environment(R);
    return decalLerp(f.texCoord, reflected);
}
