"""The report's techniques: for each, a fixed reference scene, its ground truth and the
variants drawn by softpipe (LECTURE.md's sections in order).

A technique's ``make(size)`` builds everything that is not per frame (meshes, textures,
the reference images) and returns a :class:`Setup`; each :class:`Variant`'s ``run()``
draws its frames and returns their images, (H, W, 4) float, top row first. Scenes with an
object on an empty background score the pixels the reference covers; the rest say so.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

import softpipe as sp
from softpipe.lecture.baking import bake
from softpipe.programs.bump import bump_program
from softpipe.programs.decal import DECAL
from softpipe.programs.dispersion import dispersion_program
from softpipe.programs.reflection import reflection_program
from softpipe.programs.refraction import refraction_program
from softpipe.shapes import uv_sphere, wall
from softpipe.textures import (
    CubeMap,
    Texture2D,
    cube_texel_directions,
    latlong_directions,
    latlong_texture,
    normalization_cube_map,
    sphere_map_directions,
)
from softpipe.textures.normal_maps import normal_map_from_offsets

from . import references as ref

Image = np.ndarray


@dataclass(frozen=True)
class Variant:
    """One row of a technique's table: ``run()`` draws the technique's frames."""

    name: str
    run: Callable[[], list[Image]]
    note: str = ""


@dataclass
class Setup:
    """What a technique scores its variants against.

    reference : one image per frame, (H, W, 4) float, top row first
    mask : (H, W) bool, the pixels that count
    variants : the rows, in table order
    shadow_masks : for a shadow technique, a function of a frame's image (and its frame
        index) giving the shadowed pixels, and the reference's: scored by IoU
    check : the reference against a second independent computation, if one is run
    """

    reference: list[Image]
    mask: np.ndarray
    variants: list[Variant]
    shadow_masks: tuple[Callable[[Image, int], np.ndarray], list[np.ndarray]] | None = None
    check: dict[str, object] | None = None


@dataclass(frozen=True)
class Technique:
    """A table of the report: ``name`` on the command line, the lecture section it
    measures, the scene and its reference in words, and ``make(size) -> Setup``."""

    name: str
    title: str
    lecture: str
    scene: str
    reference: str
    make: Callable[[tuple[int, int]], Setup]
    frames: int = 1


def _image(ctx: sp.Context) -> Image:
    return ctx.read_pixels_float().astype(np.float64)


def _downsample(image: Image, k: int) -> Image:
    """The mean of each k x k block: a supersampled render box-filtered to its size."""
    h, w = image.shape[0] // k, image.shape[1] // k
    return image.reshape(h, k, w, k, -1).mean(axis=(1, 3))


def _camera_state(ctx: sp.Context, camera: ref.Camera, near: float, far: float) -> None:
    """gluPerspective and gluLookAt of ``camera`` on a fresh context."""
    ctx.matrix_mode(sp.PROJECTION)
    ctx.load_identity()
    ctx.perspective(camera.fovy, ctx.width / ctx.height, near, far)
    ctx.matrix_mode(sp.MODELVIEW)
    ctx.load_identity()
    ctx.look_at(camera.eye, camera.center, camera.up)


def _coverage_mask(reference: Image) -> np.ndarray:
    """The pixels any of the reference's rays hit (alpha > 0)."""
    return reference[..., 3] > 0.0


def _covered_wholly(reference: Image) -> np.ndarray:
    """The pixels all of the reference's rays hit (alpha 1): the object's outline, whose
    anti-aliasing no variant here attempts, is left out."""
    return reference[..., 3] >= 1.0


# -- environment maps of the analytic environment ---------------------------------------
def _rgb(directions: np.ndarray) -> np.ndarray:
    return ref.environment(directions).astype(np.float32)


@lru_cache(maxsize=16)
def cube_map(size: int, seamless: bool = True) -> CubeMap:
    """The report's environment as a cube map: each texel the environment along its
    centre's direction (point-sampled), LINEAR."""
    return CubeMap(_rgb(cube_texel_directions(size)), seamless=seamless)


@lru_cache(maxsize=4)
def latlong_map(width: int) -> Texture2D:
    """The environment as a ``width`` x ``width / 2`` lat-long map (texel centres)."""
    return latlong_texture(_rgb(latlong_directions(width, width // 2)))


def sphere_map(size: int, camera: ref.Camera) -> Texture2D:
    """The environment as the sphere map for ``camera``'s view: the texel direction d
    of map space stands for B^T d in the world, B = rows (h, u, f), f toward the viewer."""
    f, s, u = camera.basis()
    basis = np.stack([s, u, -f])
    directions = sphere_map_directions(size) @ basis
    return Texture2D(_rgb(directions), wrap_s=sp.CLAMP_TO_EDGE, wrap_t=sp.CLAMP_TO_EDGE)


@lru_cache(maxsize=1)
def _white() -> Texture2D:
    return Texture2D(np.ones((1, 1, 3), np.float32), min_filter=sp.NEAREST,
                     mag_filter=sp.NEAREST)


# -- the sphere scenes (sections 1 and 3b, 3c) ----------------------------------------
GLASS_ETA = 1.0 / 1.5
DISPERSION_ETAS = (1.0 / 1.47, 1.0 / 1.52, 1.0 / 1.57)
SCHLICK = {"fresnelBias": 0.04, "fresnelScale": 0.96, "fresnelPower": 5.0}
"""Schlick's fit of glass's Fresnel reflectance (R0 = ((1 - 1.5) / (1 + 1.5))^2 = 0.04,
power 5) as the empirical formula's bias, scale and power."""


def sphere_camera(size: tuple[int, int]) -> ref.Camera:
    return ref.Camera((0.0, 0.4, 3.2), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 40.0, *size)


@lru_cache(maxsize=4)
def _sphere_mesh(rings: int) -> sp.Mesh:
    return uv_sphere(1.0, rings, 2 * rings)


def _sphere_run(size, program, textures, uniforms, rings=48, k=1) -> Callable[[], list[Image]]:
    """A frame of the unit sphere drawn with ``program`` at ``k`` x the size, box-filtered."""
    camera = sphere_camera(size)
    mesh = _sphere_mesh(rings)
    ctx = sp.Context(size[0] * k, size[1] * k)
    ctx.enable(sp.DEPTH_TEST)
    ctx.enable(sp.CULL_FACE)
    _camera_state(ctx, camera, 0.5, 10.0)
    f, s, u = camera.basis()
    uniforms = {"modelToWorld": np.eye(4), "eyePositionW": np.array(camera.eye),
                "sphereMapBasis": np.stack([s, u, -f]), **uniforms}

    def run():
        ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
        ctx.draw(mesh, program, uniforms=uniforms, textures=textures)
        image = _image(ctx)
        return [_downsample(image, k) if k > 1 else image]
    return run


def _reflection(size, environment="cube", texture=None, per_fragment=True, rings=48, k=1,
                vertex_indices=False):
    program = reflection_program(environment, per_fragment=per_fragment,
                                 vertex_indices=vertex_indices)
    textures = {"decalMap": _white(), "environmentMap": texture or cube_map(512)}
    return _sphere_run(size, program, textures, {"reflectivity": 1.0}, rings, k)


@lru_cache(maxsize=8)
def _sphere_reference(size: tuple[int, int], shade_name: str, samples: int) -> Image:
    shade = {"mirror": ref.mirror_shade, "glass": ref.glass_shade(GLASS_ETA),
             "fresnel": ref.fresnel_shade(GLASS_ETA),
             "dispersion": ref.dispersion_shade(DISPERSION_ETAS, DISPERSION_ETAS[1])}
    return ref.sphere_image(sphere_camera(size), shade[shade_name], samples=samples)


def reference_check(reference: Callable[[int], Image], bound: float) -> dict[str, object]:
    """A reference (a function of rays per pixel side) at 16 rays per pixel against the
    same at 64: RMSE and max difference over every pixel either touches."""
    from .metrics import image_errors
    usual, denser = reference(ref.DEFAULT_SAMPLES), reference(2 * ref.DEFAULT_SAMPLES)
    errors = image_errors(usual, denser, _coverage_mask(usual) | _coverage_mask(denser))
    return {"method": "16 against 64 rays per pixel", "rmse": errors["rmse"],
            "max_error": errors["max_error"], "bound_rmse": bound}


def mirror_reference_check(size: tuple[int, int]) -> dict[str, object]:
    """The mirror sphere's reference against 64 rays per pixel (:func:`reference_check`)
    and against its geometry in float32."""
    from .metrics import image_errors
    check = reference_check(lambda samples: _sphere_reference(size, "mirror", samples),
                            MIRROR_REFERENCE_BOUND)
    usual = _sphere_reference(size, "mirror", ref.DEFAULT_SAMPLES)
    single = ref.sphere_image(sphere_camera(size), ref.mirror_shade, dtype=np.float32)
    check["float32_rmse"] = image_errors(usual, single, _coverage_mask(usual))["rmse"]
    return check


MIRROR_REFERENCE_BOUND = 0.015
"""The stated bound: at 64 x 64 and more, the 16-ray mirror-sphere reference is within
this RMSE of the 64-ray one over every pixel the sphere touches (measured 0.013 at 64 x 64,
0.0086 at 128, 0.0061 at 256; the residue is at the rim, where the sphere squeezes the
environment's far side into a pixel)."""
PLANE_REFERENCE_BOUND = 0.015
"""The receding plane's 16-ray reference against 64 rays, at 64 x 64 and more (measured
0.0097 at 64 x 64, 0.0012 at 128, 0.0007 at 256: the far end, where a sub-pixel's
footprint is least affine)."""
BUMP_REFERENCE_BOUND = 0.015
"""The bump-mapped wall's 16-ray reference against 64 rays, at 64 x 64 and more
(measured 0.0101 at 64 x 64, 0.0068 at 128, 0.0044 at 256: the wall's outline)."""


def _sphere_setup(size, shade_name, variants, check=False, edges=False) -> Setup:
    """The sphere's reference; scored on the pixels it covers wholly, or with ``edges``
    on every pixel it touches (the silhouette's anti-aliasing counts)."""
    reference = _sphere_reference(size, shade_name, ref.DEFAULT_SAMPLES)
    mask = _coverage_mask(reference) if edges else _covered_wholly(reference)
    return Setup([reference], mask, variants,
                 check=mirror_reference_check(size) if check else None)


def make_reflection_vectors(size) -> Setup:
    variants = [Variant(f"R per {'fragment' if pf else 'vertex'}, {2 * r * r:,} triangles",
                        _reflection(size, per_fragment=pf, rings=r))
                for r in (12, 24, 48) for pf in (False, True)]
    return _sphere_setup(size, "mirror", variants, check=True)


def make_environment_kinds(size) -> Setup:
    camera = sphere_camera(size)
    sphere = sphere_map(512, camera)
    variants = [
        Variant("cube map 256, seamless", _reflection(size, "cube", cube_map(256))),
        Variant("cube map 256, not seamless", _reflection(size, "cube", cube_map(256, False))),
        Variant("lat-long 1024 x 512", _reflection(size, "latlong", latlong_map(1024))),
        Variant("lat-long, (u, v) per vertex",
                _reflection(size, "latlong", latlong_map(1024), per_fragment=False,
                            vertex_indices=True)),
        Variant("sphere map 512", _reflection(size, "spheremap", sphere)),
        Variant("sphere map, (s, t) per vertex",
                _reflection(size, "spheremap", sphere, per_fragment=False,
                            vertex_indices=True)),
    ]
    return _sphere_setup(size, "mirror", variants)


def make_envmap_resolution(size) -> Setup:
    variants = [Variant(f"cube map {n}", _reflection(size, "cube", cube_map(n)))
                for n in (32, 64, 128, 256, 512, 1024)]
    return _sphere_setup(size, "mirror", variants)


def make_supersampling(size) -> Setup:
    variants = [Variant(f"{k * k}x ({k * size[0]} x {k * size[1]}, box filter)",
                        _reflection(size, k=k)) for k in (1, 2, 4)]
    return _sphere_setup(size, "mirror", variants, edges=True)


def make_refraction(size) -> Setup:
    textures = {"decalMap": _white(), "environmentMap": cube_map(512)}
    base = {"transmittance": 1.0, "etaRatio": GLASS_ETA}
    c_matched = 1.0 / GLASS_ETA - 1.0
    variants = [
        Variant("Cg refract", _sphere_run(size, refraction_program("cg"), textures, base)),
        Variant("slide's t = r i + (w - k) n",
                _sphere_run(size, refraction_program("slide"), textures, base)),
        Variant(f"small angle, c = {c_matched:.2f}",
                _sphere_run(size, refraction_program("small_angle"), textures,
                            {**base, "smallAngleC": c_matched}),
                "c = 1/eta - 1 matches Snell near normal incidence"),
        Variant("small angle, c = 1 (the slide's)",
                _sphere_run(size, refraction_program("small_angle"), textures,
                            {**base, "smallAngleC": 1.0})),
    ]
    return _sphere_setup(size, "glass", variants)


def _dispersion_run(size, etas, fresnel="empirical", per_fragment=False, factors=SCHLICK):
    uniforms = {"etaRatio": np.array(etas), **factors}
    return _sphere_run(size, dispersion_program(fresnel, per_fragment),
                       {"environmentMap": cube_map(512)}, uniforms)


def make_fresnel(size) -> Setup:
    etas = (GLASS_ETA,) * 3
    variants = [
        Variant("empirical (Schlick's 0.04, 0.96, 5), per vertex", _dispersion_run(size, etas)),
        Variant("empirical, clamped, per vertex", _dispersion_run(size, etas, "clamped")),
        Variant("empirical (0.1, 1, 2), per vertex",
                _dispersion_run(size, etas, factors={"fresnelBias": 0.1, "fresnelScale": 1.0,
                                                     "fresnelPower": 2.0}),
                "bias, scale, power picked by eye, not fitted"),
        Variant("exact Fresnel, per vertex", _dispersion_run(size, etas, "exact")),
        Variant("empirical (Schlick's), per fragment",
                _dispersion_run(size, etas, per_fragment=True)),
    ]
    return _sphere_setup(size, "fresnel", variants)


def make_dispersion(size) -> Setup:
    variants = [
        Variant("one eta (no dispersion), exact Fresnel",
                _dispersion_run(size, (DISPERSION_ETAS[1],) * 3, "exact")),
        Variant("three etas, exact Fresnel, per vertex",
                _dispersion_run(size, DISPERSION_ETAS, "exact")),
        Variant("three etas, Schlick, per vertex", _dispersion_run(size, DISPERSION_ETAS)),
        Variant("three etas, Schlick, per fragment",
                _dispersion_run(size, DISPERSION_ETAS, per_fragment=True)),
    ]
    return _sphere_setup(size, "dispersion", variants)


# -- texture filtering on a receding plane (textures.md) -------------------------------
PLANE_WAVES = np.array([
    # channel, amplitude, k_u, k_v (cycles per repeat), phase, unused
    [0, 0.20, 8, 0, 0.0, 0], [0, 0.15, 5, 13, 1.0, 0],
    [1, 0.20, 0, 8, 0.5, 0], [1, 0.15, 12, -7, 2.0, 0],
    [2, 0.20, 6, 6, 1.5, 0], [2, 0.15, -17, 3, 0.3, 0],
])
"""The plane's texture: 0.5 plus these plane waves per channel (a band-limited signal;
its 128 x 128 texture holds at least 7 texels per period)."""
PLANE_TEXELS = 128


def plane_camera(size) -> ref.Camera:
    return ref.Camera((0.0, 0.2, 0.0), (0.0, -0.4, -4.0), (0.0, 1.0, 0.0), 60.0, *size)


def _plane_uv(points: np.ndarray) -> np.ndarray:
    return points[..., [0, 2]] * np.array([0.5, -0.5])


def _plane_in_bounds(points: np.ndarray) -> np.ndarray:
    return (np.abs(points[..., 0]) <= 20.0) & (points[..., 2] <= -0.5) & (points[..., 2] >= -40.0)


def plane_reference(size, samples: int = ref.DEFAULT_SAMPLES) -> Image:
    """The receding plane y = -1 (|x| <= 20, -40 <= z <= -0.5), its texture's signal
    averaged exactly over each sub-pixel's footprint (:func:`~.references.box_filtered_waves`)."""
    camera = plane_camera(size)
    points, uv, e_x, e_y, hit = ref.plane_footprints(camera, samples, (0, -1, 0), (0, 1, 0),
                                                     _plane_uv)
    hit &= _plane_in_bounds(points)
    rgb = ref.box_filtered_waves(uv, e_x, e_y, PLANE_WAVES)
    grid = np.concatenate([np.where(hit[..., None], rgb, 0.0), hit[..., None]], axis=-1)
    return ref.resolve(grid, samples)


def _plane_texture(min_filter: int, mag_filter: int) -> Texture2D:
    centres = (np.arange(PLANE_TEXELS) + 0.5) / PLANE_TEXELS
    s, t = np.meshgrid(centres, centres)
    uv = np.stack([s, t], axis=-1)
    zero = np.zeros_like(uv)
    texels = ref.box_filtered_waves(uv, zero, zero, PLANE_WAVES)
    return Texture2D(texels.astype(np.float32), min_filter=min_filter, mag_filter=mag_filter)


def make_sampling(size) -> Setup:
    positions = np.array([[-20, -1, -0.5], [20, -1, -0.5], [20, -1, -40], [-20, -1, -40]], float)
    plane = sp.Mesh(positions, [[0, 1, 2], [0, 2, 3]], texcoords=_plane_uv(positions))
    camera = plane_camera(size)

    def run_with(texture):
        ctx = sp.Context(*size)
        _camera_state(ctx, camera, 0.1, 100.0)

        def run():
            ctx.clear(sp.COLOR_BUFFER_BIT)
            ctx.draw(plane, DECAL, textures={"decalMap": texture})
            return [_image(ctx)]
        return run
    filters = [("NEAREST", sp.NEAREST, sp.NEAREST), ("LINEAR", sp.LINEAR, sp.LINEAR),
               ("NEAREST_MIPMAP_NEAREST", sp.NEAREST_MIPMAP_NEAREST, sp.NEAREST),
               ("LINEAR_MIPMAP_NEAREST", sp.LINEAR_MIPMAP_NEAREST, sp.LINEAR),
               ("LINEAR_MIPMAP_LINEAR (trilinear)", sp.LINEAR_MIPMAP_LINEAR, sp.LINEAR)]
    variants = [Variant(name, run_with(_plane_texture(minf, magf)))
                for name, minf, magf in filters]
    reference = plane_reference(size)
    return Setup([reference], _covered_wholly(reference), variants,
                 check=reference_check(lambda k: plane_reference(size, k), PLANE_REFERENCE_BOUND))


# -- bump mapping (section 2) ------------------------------------------------------------
BUMP_AMPLITUDE, BUMP_FREQUENCY = 0.04, 2.0
BUMP_LIGHT = np.array([0.4, 0.5, 0.6])
BUMP_TEXELS = 256


def bump_camera(size) -> ref.Camera:
    return ref.Camera((0.5, 0.3, 2.4), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 50.0, *size)


def bump_slopes(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(dh/dx, dh/dy) of the wall's height h = A sin(2 pi f x) sin(2 pi f y)."""
    w = 2.0 * np.pi * BUMP_FREQUENCY
    a = BUMP_AMPLITUDE * w
    return (a * np.cos(w * x) * np.sin(w * y), a * np.sin(w * x) * np.cos(w * y))


def bump_reference(size, samples: int = ref.DEFAULT_SAMPLES) -> Image:
    """The wall z = 0, |x|, |y| <= 1, lit as C8E2f: ``clamp(n . L, 0, 1)`` with the exact
    normal ``normalize(-dh/dx, -dh/dy, 1)`` and ``L = normalize(light - p)`` per ray."""
    points, hit = ref.plane_hits(bump_camera(size), samples, (0, 0, 0), (0, 0, 1))
    hit &= (np.abs(points[..., 0]) <= 1.0) & (np.abs(points[..., 1]) <= 1.0)
    hx, hy = bump_slopes(points[..., 0], points[..., 1])
    n = np.stack([-hx, -hy, np.ones_like(hx)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    light = BUMP_LIGHT - points
    light /= np.linalg.norm(light, axis=-1, keepdims=True)
    value = np.where(hit, np.clip(np.sum(n * light, axis=-1), 0.0, 1.0), 0.0)
    grid = np.stack([value, value, value, hit.astype(float)], axis=-1)
    return ref.resolve(grid, samples)


@lru_cache(maxsize=1)
def _normal_map() -> Texture2D:
    """The height field's exact normals at the texel centres (s, t) -> (x, y) = 2 (s, t) - 1."""
    centres = (np.arange(BUMP_TEXELS) + 0.5) / BUMP_TEXELS * 2.0 - 1.0
    x, y = np.meshgrid(centres, centres)
    hx, hy = bump_slopes(x, y)
    return normal_map_from_offsets(-hx, -hy, min_filter=sp.LINEAR_MIPMAP_LINEAR)


def _wall_run(size, program, textures) -> Callable[[], list[Image]]:
    mesh = wall(1.0)
    ctx = sp.Context(*size)
    _camera_state(ctx, bump_camera(size), 0.1, 10.0)
    uniforms = {"lightPosition": BUMP_LIGHT}

    def run():
        ctx.clear(sp.COLOR_BUFFER_BIT)
        ctx.draw(mesh, program, uniforms=uniforms, textures=textures)
        return [_image(ctx)]
    return run


def _bump_run(size, cube_size: int | None):
    if cube_size is None:
        return _wall_run(size, bump_program("exact"), {"normalMap": _normal_map()})
    return _wall_run(size, bump_program("cube"), {
        "normalMap": _normal_map(), "normalizeCube": normalization_cube_map(cube_size)})


def _bump_setup(size, variants, check=False) -> Setup:
    reference = bump_reference(size)
    return Setup([reference], _covered_wholly(reference), variants,
                 check=reference_check(lambda k: bump_reference(size, k), BUMP_REFERENCE_BOUND)
                 if check else None)


def make_normalization(size) -> Setup:
    variants = [Variant(f"normalization cube map {n}", _bump_run(size, n))
                for n in (16, 32, 64, 128, 256, 512)]
    variants.append(Variant("exact normalize", _bump_run(size, None)))
    return _bump_setup(size, variants, check=True)


def make_baking(size) -> Setup:
    variants = [Variant("per frame, exact normalize", _bump_run(size, None)),
                Variant("per frame, normalization cube map 64", _bump_run(size, 64))]
    for texels in (64, 256, 1024):
        baked = bake(wall(1.0), bump_program("exact"), texels,
                     uniforms={"lightPosition": BUMP_LIGHT},
                     textures={"normalMap": _normal_map()})
        variants.append(Variant(f"baked {texels} x {texels}, LINEAR",
                                _wall_run(size, DECAL, {"decalMap": baked}),
                                "baked once (not timed); valid while the light stays"))
    return _bump_setup(size, variants)


# -- the lecture's replays: planar mirror (3a) ----------------------------------------
MIRROR_EYE, MIRROR_CENTER = (0.0, 2.2, 4.6), (0.0, 0.3, 0.0)
FLOOR_RGBA = np.array([0.7, 0.0, 0.0, 0.4])


def mirror_reference(size, mirror, samples: int = ref.DEFAULT_SAMPLES) -> Image:
    """The mirror listing's image with lighting off, by ray casting: per ray the nearest
    of the figure (its vertex colour) and the floor square; on the floor, the reflected
    ray (from the floor point along reflect(d, (0, 1, 0)), i.e. toward it from the eye
    mirrored in y = 0) is cast against the figure, and the floor's colour blended over
    what it finds (or the clear colour) with alpha 0.4."""
    camera = ref.Camera(MIRROR_EYE, MIRROR_CENTER, (0.0, 1.0, 0.0), 40.0, *size)
    figure = mirror.ninja_mesh()
    triangles = figure.positions[figure.triangles]
    colors = figure.colors[figure.triangles[:, 0], :3]
    clear = np.array([0.05, 0.05, 0.1])
    eye = np.asarray(MIRROR_EYE)
    rays = camera.window_rays(samples)
    t_fig, hit_fig = ref.cast(camera, samples, eye, eye + rays, triangles, (0.0, np.inf))
    floor, on_plane = ref.plane_hits(camera, samples, (0, 0, 0), (0, 1, 0))
    half = mirror.FLOOR_HALF_SIZE
    on_floor = on_plane & (np.abs(floor[..., 0]) <= half) & (np.abs(floor[..., 2]) <= half)
    t_floor = np.linalg.norm(floor - eye, axis=-1)
    floor_visible = on_floor & ((hit_fig < 0) | (t_floor < t_fig))
    mirrored_eye = eye * np.array([1.0, -1.0, 1.0])
    targets = np.where(floor_visible[..., None], floor, np.nan)
    _, hit_reflected = ref.cast(camera, samples, mirrored_eye, targets, triangles,
                                (1.0, np.inf), through_plane_y=0.0)
    behind = np.where((hit_reflected >= 0)[..., None], colors[hit_reflected], clear)
    rgb = np.where((hit_fig >= 0)[..., None], colors[hit_fig], clear)
    blended = FLOOR_RGBA[3] * FLOOR_RGBA[:3] + (1.0 - FLOOR_RGBA[3]) * behind
    rgb = np.where((floor_visible & ~((hit_fig >= 0) & (t_fig < t_floor)))[..., None],
                   blended, rgb)
    grid = np.concatenate([rgb, np.ones(rgb.shape[:-1] + (1,))], axis=-1)
    return ref.resolve(grid, samples)


def _mirror_without_stencil(mirror, ctx: sp.Context) -> None:
    """The listing less its stencil test: the reflected figure is not clipped to the
    floor (the lecture's warning for oblique views)."""
    ctx.enable(sp.DEPTH_TEST)
    ctx.push_matrix()
    ctx.scale(1.0, -1.0, 1.0)
    mirror.drawNinja(ctx)
    ctx.pop_matrix()
    ctx.enable(sp.BLEND)
    ctx.blend_func(sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA)
    ctx.color(*FLOOR_RGBA)
    mirror.drawFloor(ctx)
    ctx.disable(sp.BLEND)
    mirror.drawNinja(ctx)


def make_planar_mirror(size) -> Setup:
    from softpipe.lecture import mirror

    def run_with(draw, k=1):
        ctx = sp.Context(size[0] * k, size[1] * k)

        def run():
            mirror.set_up_view(ctx)
            ctx.disable(sp.LIGHTING)
            draw(ctx)
            image = _image(ctx)
            return [_downsample(image, k) if k > 1 else image]
        return run
    variants = [
        Variant("listing (stencil)", run_with(mirror.mirror)),
        Variant("listing, front faces culled in the mirrored pass",
                run_with(lambda ctx: mirror.mirror(ctx, culling=True))),
        Variant("no stencil test", run_with(lambda ctx: _mirror_without_stencil(mirror, ctx)),
                "the reflection shows outside the floor"),
        Variant("listing, 4x supersampled", run_with(mirror.mirror, k=2)),
    ]
    reference = mirror_reference(size, mirror)
    return Setup([reference], np.ones(reference.shape[:2], bool), variants)


# -- projected planar shadow (4) --------------------------------------------------------
SHADOW_FRAMES = 8
SHADOW_LIGHT_STEP = np.array([4.0, 0.0, 0.0, 0.0])
"""The animation: the light moves this far along x each frame."""
GROUND_RGB, SKY_RGB = np.array([0.35, 0.6, 0.3]), np.array([0.55, 0.7, 0.9])


def _shadow_lights(shadow) -> list[np.ndarray]:
    return [shadow.LIGHT_POSITION + k * SHADOW_LIGHT_STEP for k in range(SHADOW_FRAMES)]


def _jet_world(shadow) -> np.ndarray:
    """The jet's triangles in world space: glRotatef(xRot, 1, 0, 0) glRotatef(yRot, 0, 1, 0)."""
    import trimesh
    rotate = trimesh.transformations.rotation_matrix
    model = (rotate(np.radians(shadow.X_ROT), (1, 0, 0))
             @ rotate(np.radians(shadow.Y_ROT), (0, 1, 0)))
    jet = shadow.jet_mesh()
    positions = jet.positions @ model[:3, :3].T + model[:3, 3]
    return positions[jet.triangles]


def shadow_reference(size, shadow, light, samples: int = ref.DEFAULT_SAMPLES):
    """One frame of the shadow scene without the jet's own pixels: per ray the ground
    square y = 0 (|x|, |z| <= 140) or the sky; a ground point is in shadow where the
    segment from it to the light meets the jet (ray casting, exact footprint), and then
    its colour is half the ground's (the shadow colour (0, 0, 0, 0.5) blended once).

    Returns (image, unshadowed image, shadow coverage (H, W), object pixels (H, W) bool:
    those any ray of which meets the jet or the light's sphere, and their neighbours).
    """
    camera = ref.Camera((0.0, 160.0, 260.0), (0.0, 20.0, 0.0), (0.0, 1.0, 0.0), 45.0, *size)
    jet = _jet_world(shadow)
    import trimesh
    bulb = trimesh.creation.uv_sphere(5.0, count=(10, 10))       # glutSolidSphere(5, 10, 10)
    objects = np.concatenate([jet, bulb.vertices[bulb.faces] + light[:3]])
    eye = np.asarray(camera.eye)
    _, on_object = ref.cast(camera, samples, eye, eye + camera.window_rays(samples), objects,
                            (0.0, np.inf))
    ground, hit = ref.plane_hits(camera, samples, (0, 0, 0), (0, 1, 0))
    half = shadow.GROUND_HALF_SIZE
    hit &= (np.abs(ground[..., 0]) <= half) & (np.abs(ground[..., 2]) <= half)
    targets = np.where(hit[..., None], ground, np.nan)
    _, blocker = ref.cast(camera, samples, light[:3], targets, jet, (1e-9, 1.0 - 1e-9),
                          through_plane_y=0.0)
    shadowed = blocker >= 0
    lit = np.where(hit[..., None], GROUND_RGB, SKY_RGB)
    rgb = np.where(shadowed[..., None], 0.5 * lit, lit)
    ones = np.ones(hit.shape + (1,))
    image = ref.resolve(np.concatenate([rgb, ones], axis=-1), samples)
    unshadowed = ref.resolve(np.concatenate([lit, ones], axis=-1), samples)
    coverage = ref.resolve(shadowed[..., None].astype(float), samples)[..., 0]
    touched = ref.resolve((on_object >= 0)[..., None].astype(float), samples)[..., 0] > 0
    padded = np.pad(touched, 1)
    near = np.zeros_like(touched)
    for dy in range(3):
        for dx in range(3):
            near |= padded[dy:dy + touched.shape[0], dx:dx + touched.shape[1]]
    return image, unshadowed, coverage, near


class _Refreshed:
    """Stands in for softpipe/lecture/shadow.py's ShadowTexture: asks it for the texture of the
    light only every ``every`` frames, keeping the stale texture in between (a cache
    refreshed on a budget, not on every change)."""

    def __init__(self, cache, every: int):
        self.cache, self.every, self.frame, self.light = cache, every, 0, None

    def texture(self, light, *args):
        if self.frame % self.every == 0:
            self.light = light
        self.frame += 1
        return self.cache.texture(self.light, *args)


def make_shadow(size) -> Setup:
    from softpipe.lecture import shadow
    lights = _shadow_lights(shadow)
    frames = [shadow_reference(size, shadow, light) for light in lights]
    objects = np.logical_or.reduce([frame[3] for frame in frames])
    mask = ~objects

    def every_frame(order):
        ctx = sp.Context(*size)

        def run():
            images = []
            for light in lights:
                shadow.set_up_view(ctx)
                order(ctx, light)
                images.append(_image(ctx))
            return images
        return run

    def cached(texels, every):
        ctx = sp.Context(*size)

        def run():
            cache = _Refreshed(shadow.ShadowTexture(texels), every)
            images = []
            for light in lights:
                shadow.set_up_view(ctx)
                shadow.render_scene_cached(ctx, cache, light)
                images.append(_image(ctx))
            return images
        return run

    def shadowed(image, k):
        return np.max(np.abs(image[..., :3] - frames[k][1][..., :3]), axis=-1) > 0.1

    variants = [
        Variant("every frame, listing order", every_frame(shadow.render_scene),
                "opaque black (blending off), not clipped to the ground"),
        Variant("every frame, text order", every_frame(shadow.render_scene_text_order),
                "opaque black, not clipped"),
        Variant("every frame, stencil-clipped, blended once",
                every_frame(shadow.render_scene_done_right)),
        Variant("cached 512, re-rendered every frame", cached(512, 1)),
        Variant("cached 512, re-rendered every 4th frame", cached(512, 4)),
        Variant("cached 512, rendered once", cached(512, SHADOW_FRAMES)),
        Variant("cached 1024, re-rendered every 4th frame", cached(1024, 4)),
    ]
    return Setup([frame[0] for frame in frames], mask, variants,
                 shadow_masks=(lambda image, k: shadowed(image, k) & mask,
                               [(frame[2] >= 0.5) & mask for frame in frames]))


TECHNIQUES: dict[str, Technique] = {t.name: t for t in (
    Technique("reflection-vectors", "Per-vertex vs per-fragment reflection vectors",
              "1b (C7E1v/C7E2f)",
              "a mirror sphere (reflectivity 1) in the analytic environment, cube map 512, "
              "UV spheres of three tessellations",
              "ray-traced sphere, exact reflection, environment evaluated in closed form, "
              "16 rays per pixel; scored on the pixels the sphere covers wholly",
              make_reflection_vectors),
    Technique("environment-maps", "Cube map vs lat-long vs sphere map", "1a, 1b, 1c",
              "the mirror sphere, R per fragment (or map coordinates per vertex), maps of "
              "similar texel counts made at texel centres from the analytic environment",
              "as reflection-vectors", make_environment_kinds),
    Technique("envmap-resolution", "Environment-map resolution", "1b",
              "the mirror sphere, R per fragment, cube maps 32 ... 1024 (LINEAR, seamless)",
              "as reflection-vectors", make_envmap_resolution),
    Technique("supersampling", "Supersampling 1x / 4x / 16x", "1b",
              "the mirror sphere, R per fragment, cube map 512, rendered at k times the "
              "size and box-filtered down (each frame includes the filter)",
              "as reflection-vectors, but scored on every pixel the sphere touches",
              make_supersampling),
    Technique("sampling", "Texture filtering: NEAREST / LINEAR / mipmapped", "textures.md",
              "a receding textured plane (40 x 39.5 units, texture repeating every 2), a "
              "128 x 128 texture of a band-limited signal (plane waves)",
              "the signal averaged exactly over each of 16 sub-pixel footprints per pixel "
              "(product of sincs of the perspective map's local linearization); pixels "
              "covered wholly",
              make_sampling),
    Technique("refraction", "Cg refract vs the slide's formula vs small angle",
              "3b (C7E3v/C7E4f)",
              "a glass sphere's first interface, eta = 1/1.5, cube map 512",
              "ray-traced sphere, Snell refraction at the first interface, 16 rays per pixel, "
              "pixels covered wholly",
              make_refraction),
    Technique("fresnel", "Empirical vs exact Fresnel", "3c (C7E5v/C7E6f)",
              "the glass sphere, reflection and refraction (one eta) mixed by the "
              "reflection factor",
              "ray-traced sphere, exact Fresnel reflectance, exact reflection and refraction",
              make_fresnel),
    Technique("dispersion", "Chromatic dispersion", "3c (C7E5v/C7E6f)",
              "the glass sphere, etaRatio = 1/(1.47, 1.52, 1.57) (blue bends most)",
              "ray-traced sphere, one Snell ray per channel, exact Fresnel (eta of green)",
              make_dispersion),
    Technique("normalization", "Normalization cube map vs exact normalize",
              "2 (C8E1v/C8E2f)",
              "a bump-mapped wall lit by a near point light; normal map 256 x 256 "
              "(trilinear) of h = 0.04 sin(4 pi x) sin(4 pi y)",
              "per ray: the exact normal of h and the exact light vector, clamp(n . L, 0, 1), "
              "16 rays per pixel; pixels covered wholly", make_normalization),
    Technique("baking", "Baked vs per-frame bump lighting", "2",
              "the bump-mapped wall; baked with bump_program('exact') into textures",
              "as normalization", make_baking),
    Technique("planar-mirror", "Planar mirror with the stencil buffer", "3a",
              "softpipe.lecture.mirror's listing, lighting off (so every colour is a vertex "
              "colour and the reference can be exact)",
              "ray casting: camera rays against the figure and the floor, reflected rays "
              "from the floor against the figure (Moller-Trumbore), 16 rays per pixel",
              make_planar_mirror),
    Technique("shadow", "Projected shadow: every frame vs cached in a texture", "4",
              f"softpipe.lecture.shadow's scene over an animation of {SHADOW_FRAMES} frames, the "
              "light moving 4 units along x per frame; the ground's and the sky's pixels "
              "are scored, not the jet's or the light's (nor their neighbours)",
              "per ground point the segment to the light cast against the jet "
              "(Moller-Trumbore): the exact footprint, shadow = half the ground colour; "
              "16 rays per pixel; IoU of the shadowed pixels (variant: darker than the "
              "unshadowed ground by > 0.1; reference: shadow coverage >= 1/2)",
              make_shadow, frames=SHADOW_FRAMES),
)}
