"""The lecture's programs against their GLSL twins (softpipe.gl.lecture) on llvmpipe.

For every program and variant the reference scene is drawn by softpipe and by the GLSL
program in the GL twin: an icosphere in the procedural environment's cube map (eye about
3.5 units away, the icosphere turned by a model matrix) for chapter 7, the bump wall seen
obliquely for chapter 8. At least 99.5% of the covered pixels must agree within 2/255,
and every pixel that does not must lie in a case GL leaves to the implementation (or to
float32 rounding), which the comparison finds per pixel from its own float64 evaluation
of the formulas (a NumPy rasterizer of the same triangles, perspective-correct
barycentrics, the Cg formulas written again here) and counts:

- ``coverage``: covered in one image only, on the silhouette: the fill rule's tie (and
  facing) on an edge, decided on float32 vertices by GL and float64 ones by softpipe;
- ``cube_tie``: a cube-map lookup vector whose two largest |components| are within 1e-4
  (relative) of each other: the face choice is a tie up to rounding (GL 4.6 8.13 leaves
  ties open; without seamless filtering the two faces' edge texels differ);
- ``tir_zero``: T = 0 under total internal reflection (all three vertices of the
  triangle, T being interpolated): the cube lookup of the zero vector is undefined; and
  an interpolated T shorter than 0.01, in a triangle across the TIR boundary near its
  zero vertices, whose direction the implementation's interpolation rounding sets (on
  the icosphere, 1 such pixel differs, by 3/255);
- ``critical``: a vertex (or fragment) within rounding (|cosT2| < 1e-5) of the critical
  angle, where float32 and float64 disagree on whether T is 0;
- ``seam``: lat-long, a direction within 1e-5 of the seam (u wraps) or of a pole (u is
  any value), where interpolating per-vertex (u, v) depends on the side rounding picks;
- ``rim``: sphere map, within rounding of the singular direction (m < 1e-3).

The measured numbers (docs/glsl.md) print with ``pytest -s``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import pytest
import trimesh

import softpipe as sp
from softpipe import programs
from softpipe.gl import GLContext, GLSLProgram, lecture
from softpipe.shapes import wall
from softpipe.textures import (
    checker_decal,
    cube_to_latlong,
    cube_to_sphere_map,
    normalization_cube_map,
)
from softpipe.textures.normal_maps import normal_map_from_height
from tests.conftest import environment_cube, pixel_difference, set_camera

SIZE = 192
TOLERANCE = 2                          # of 255
EYE = np.array([0.9, 0.7, 3.4])
WALL_EYE = np.array([0.9, -0.6, 2.1])
GLASS = 1.0 / 1.5                      # air into glass
BUBBLE = 1.3                           # water into air: total internal reflection
CUBE_TIE, CRITICAL, SEAM, RIM, LOD_SLACK, TINY_T = 1e-4, 1e-5, 1e-5, 1e-3, 0.05, 1e-2


# -- the scenes -------------------------------------------------------------------------
def camera(ctx: sp.Context, eye: np.ndarray, fovy: float) -> None:
    """Both scenes' camera: 0.5 to 20 in front of ``eye``, looking at the origin."""
    set_camera(ctx, eye, fovy, far=20.0)


def sphere_model(ctx: sp.Context) -> None:
    """The sphere's model matrix, after the camera: a turn, so modelToWorld is not I."""
    ctx.rotate(40.0, 0.3, 1.0, 0.2)


@functools.lru_cache(maxsize=1)
def sphere_matrices() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(view, modelToWorld, modelViewProj) of the sphere scene."""
    ctx = sp.Context(1, 1)
    camera(ctx, EYE, 40.0)
    view = ctx.get_matrix(sp.MODELVIEW)
    sphere_model(ctx)
    model_view = ctx.get_matrix(sp.MODELVIEW)
    return view, np.linalg.inv(view) @ model_view, ctx.get_matrix(sp.PROJECTION) @ model_view


@functools.lru_cache(maxsize=1)
def sphere() -> sp.Mesh:
    """The issue's reference object: an icosphere (1,280 triangles, exact normals), with
    texture coordinates by longitude and latitude for the decal (triangles across the
    longitude seam interpolate across the decal, the same in both renderers)."""
    ico = trimesh.creation.icosphere(subdivisions=3)
    unit = ico.vertices / np.linalg.norm(ico.vertices, axis=1, keepdims=True)
    texcoords = np.stack([np.arctan2(unit[:, 0], unit[:, 2]) / (2 * np.pi) + 0.5,
                          np.arccos(np.clip(-unit[:, 1], -1.0, 1.0)) / np.pi], axis=1)
    return sp.Mesh(unit, ico.faces, normals=unit, texcoords=texcoords)


@functools.lru_cache(maxsize=1)
def bump_wall() -> sp.Mesh:
    return wall(1.0, cells=4)


@functools.lru_cache(maxsize=2)
def bump_textures(mipmapped: bool = False) -> dict[str, object]:
    """The normal map of a height field (64 x 64, or 256 x 256 of finer bumps with a mip
    chain) and the normalization cube map."""
    side = 256 if mipmapped else 64
    j, i = np.mgrid[:side, :side] / side
    height = (np.sin(2 * np.pi * 3 * i) * np.cos(2 * np.pi * 2 * j)
              + 0.5 * np.sin(2 * np.pi * 5 * (i + j)))
    if mipmapped:
        height = height + 0.5 * np.sin(2 * np.pi * 24 * i) * np.sin(2 * np.pi * 16 * j)
        normal_map = normal_map_from_height(height, scale=8.0, min_filter=sp.LINEAR_MIPMAP_LINEAR)
    else:
        normal_map = normal_map_from_height(height, scale=2.0)
    return {"normalMap": normal_map, "normalizeCube": normalization_cube_map(32)}


@functools.lru_cache(maxsize=2)
def decal(mipmapped: bool = False) -> sp.textures.Texture2D:
    if mipmapped:
        return checker_decal(256, 16, min_filter=sp.LINEAR_MIPMAP_LINEAR)
    return checker_decal(64, 8)


@dataclass(frozen=True)
class Case:
    """One variant: the two programs, the scene and the inputs they share."""

    program: str
    options: tuple
    uniforms: dict
    environment: str = "cube"
    mipmapped: bool = False            # decal or normal map LINEAR_MIPMAP_LINEAR

    @property
    def name(self) -> str:
        options = ",".join(f"{key}={value}" for key, value in self.options)
        eta = self.uniforms.get("etaRatio")
        suffix = f" eta={eta:.3g}" if isinstance(eta, float) else ""
        return f"{self.program}({options}){suffix}" + " mipmapped" * self.mipmapped

    @property
    def wall(self) -> bool:
        return self.program == "bump"

    def programs(self) -> tuple[sp.Program, GLSLProgram]:
        if self.program == "decal":
            return programs.DECAL, lecture.DECAL
        factory = f"{self.program}_program"
        kwargs = dict(self.options)
        return getattr(programs, factory)(**kwargs), getattr(lecture, factory)(**kwargs)

    def textures(self) -> dict[str, object]:
        if self.wall:
            textures = dict(bump_textures(self.mipmapped))
            if dict(self.options)["normalize"] == "exact":
                del textures["normalizeCube"]
            return textures
        cube = environment_cube(128)
        maps = {"cube": lambda: cube, "latlong": lambda: cube_to_latlong(cube, 256, 128),
                "spheremap": lambda: cube_to_sphere_map(cube, 256, sphere_matrices()[0][:3, :3])}
        return {"environmentMap": maps[self.environment](), "decalMap": decal(self.mipmapped)}

    def all_uniforms(self) -> dict[str, object]:
        if self.wall:
            return {"lightPosition": np.array([0.6, 0.8, 1.2]), "eyePosition": WALL_EYE,
                    "ambient": 0.1, "diffuseColor": np.array([0.9, 0.8, 0.7]),
                    "specularColor": np.array([0.5, 0.5, 0.5]), "shininess": 24.0,
                    **self.uniforms}
        view, model_to_world, _ = sphere_matrices()
        return {"modelToWorld": model_to_world, "eyePositionW": EYE,
                "sphereMapBasis": view[:3, :3], **self.uniforms}


def reflection(environment: str, per_fragment: bool = False, vertex_indices: bool = False):
    return Case("reflection", (("environment", environment), ("per_fragment", per_fragment),
                               ("vertex_indices", vertex_indices)),
                {"reflectivity": 0.7}, environment)


def refraction(formula: str, eta: float = GLASS):
    uniforms = {"transmittance": 0.85}
    uniforms.update({"smallAngleC": 1.0} if formula == "small_angle" else {"etaRatio": eta})
    return Case("refraction", (("formula", formula),), uniforms)


def dispersion(fresnel: str, per_fragment: bool = False):
    return Case("dispersion", (("fresnel", fresnel), ("per_fragment", per_fragment)),
                {"etaRatio": np.array([0.64, 0.66, 0.68]), "fresnelBias": 0.1,
                 "fresnelScale": 1.4, "fresnelPower": 2.0})


def bump(normalize: str, specular: bool, mipmapped: bool = False):
    return Case("bump", (("normalize", normalize), ("specular", specular)), {},
                mipmapped=mipmapped)


CASES = [
    reflection("cube"), reflection("cube", per_fragment=True),
    reflection("latlong"), reflection("latlong", per_fragment=True),
    reflection("latlong", vertex_indices=True),
    reflection("spheremap"), reflection("spheremap", per_fragment=True),
    reflection("spheremap", vertex_indices=True),
    refraction("cg"), refraction("cg", BUBBLE), refraction("slide"),
    refraction("slide", BUBBLE), refraction("small_angle"),
    dispersion("empirical"), dispersion("clamped"), dispersion("exact"),
    dispersion("empirical", per_fragment=True),
    bump("cube", False), bump("exact", False), bump("cube", True), bump("exact", True),
    Case("decal", (), {}), Case("decal", (), {}, mipmapped=True),
]


def draw(ctx: sp.Context, case: Case, program) -> tuple[np.ndarray, np.ndarray]:
    """(colour (H, W, 4) uint8, covered (H, W) bool) of the case drawn into ``ctx``."""
    ctx.clear_color(0.0, 0.0, 0.0, 0.0)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.enable(sp.DEPTH_TEST)
    ctx.enable(sp.CULL_FACE)
    if case.wall:
        camera(ctx, WALL_EYE, 60.0)
        mesh = bump_wall()
    else:
        camera(ctx, EYE, 40.0)
        sphere_model(ctx)
        mesh = sphere()
    ctx.draw(mesh, program=program, uniforms=case.all_uniforms(), textures=case.textures())
    return ctx.read_pixels(), ctx.read_depth() < 1.0


# -- the float64 evaluation -------------------------------------------------------------
def unit(v: np.ndarray) -> np.ndarray:
    """v / |v|; the zero vector (uncovered pixels) stays zero."""
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(length > 0.0, length, 1.0)


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def reflect(i: np.ndarray, n: np.ndarray) -> np.ndarray:
    return i - 2.0 * np.sum(n * i, axis=-1, keepdims=True) * n


def cos_t2(i: np.ndarray, n: np.ndarray, eta: float) -> np.ndarray:
    cos_i = -np.sum(i * n, axis=-1)
    return 1.0 - eta * eta * (1.0 - cos_i * cos_i)


def refract(i: np.ndarray, n: np.ndarray, eta: float) -> np.ndarray:
    c2 = cos_t2(i, n, eta)
    k = eta * -np.sum(i * n, axis=-1) - np.sqrt(np.abs(c2))
    return (eta * i + k[..., None] * n) * (c2 > 0.0)[..., None]


class Raster:
    """The scene's front-facing triangles rasterized in float64: per pixel (top row
    first) the triangle whose interior holds its centre and its perspective-correct
    barycentrics."""

    def __init__(self, clip: np.ndarray, triangles: np.ndarray, size: int):
        self.triangles = triangles
        window = (clip[:, :2] / clip[:, 3:] + 1.0) * size / 2.0
        self.window, self.w, self.size = window, clip[:, 3], size
        ids = np.full((size, size), -1)
        weights = np.zeros((size, size, 3))
        for k, corners in enumerate(triangles):
            p = window[corners]
            area = cross2(p[1] - p[0], p[2] - p[0])
            if not area > 0.0:                          # back-facing: culled
                continue
            (x0, y0), (x1, y1) = np.floor(p.min(0)).astype(int), np.ceil(p.max(0)).astype(int)
            x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, size), min(y1, size)
            y, x = np.mgrid[y0:y1, x0:x1] + 0.5
            centres = np.stack([x, y], axis=-1)
            edges = np.stack([cross2(p[(m + 2) % 3] - p[(m + 1) % 3], centres - p[(m + 1) % 3])
                              for m in range(3)], axis=-1) / area
            inside = np.all(edges >= 0.0, axis=-1)
            rows, cols = np.nonzero(inside)
            w = edges[inside] / clip[corners, 3]
            ids[rows + y0, cols + x0] = k
            weights[rows + y0, cols + x0] = w / w.sum(axis=1, keepdims=True)
        self.ids, self.weights = ids[::-1], weights[::-1]
        self.covered = self.ids >= 0

    def interpolate(self, values: np.ndarray) -> np.ndarray:
        """Per-vertex (N, k) values at each covered pixel's centre: (H, W, k)."""
        corners = self.triangles[np.maximum(self.ids, 0)]
        return np.einsum("hwc,hwck->hwk", self.weights, values[corners])

    def quad_values(self, values: np.ndarray) -> np.ndarray:
        """(H, W, 2, 2, k): each covered pixel's triangle's per-vertex ``values`` at the four
        centres of the pixel's 2x2 quad (window coordinates, [.., y, x]), extrapolated from
        the triangle's plane as GL evaluates its helper pixels for derivatives."""
        corners = self.triangles[np.maximum(self.ids, 0)]                 # (H, W, 3)
        p, w = self.window[corners], self.w[corners]                        # (H, W, 3, 2)
        row, col = np.mgrid[:self.size, :self.size]
        y = self.size - 1 - row                                              # window row
        out = np.empty(self.ids.shape + (2, 2, values.shape[1]))
        area = cross2(p[..., 1, :] - p[..., 0, :], p[..., 2, :] - p[..., 0, :])
        area = np.where(area > 0.0, area, 1.0)
        for qy in (0, 1):
            for qx in (0, 1):
                centre = np.stack([col - col % 2 + qx + 0.5, y - y % 2 + qy + 0.5], axis=-1)
                edges = np.stack([cross2(p[..., (m + 2) % 3, :] - p[..., (m + 1) % 3, :],
                                         centre - p[..., (m + 1) % 3, :]) for m in range(3)],
                                 axis=-1) / area[..., None] / w
                total = edges.sum(axis=-1, keepdims=True)
                weights = edges / np.where(total != 0.0, total, 1.0)      # 0: uncovered
                out[:, :, qy, qx] = np.einsum("hwc,hwck->hwk", weights, values[corners])
        return out

    def any_vertex(self, flags: np.ndarray) -> np.ndarray:
        return self.covered & flags[self.triangles[np.maximum(self.ids, 0)]].any(axis=-1)

    def all_vertices(self, flags: np.ndarray) -> np.ndarray:
        return self.covered & flags[self.triangles[np.maximum(self.ids, 0)]].all(axis=-1)


def lod_sensitive(raster: Raster, texcoords: np.ndarray, texture) -> np.ndarray:
    """Pixels whose mipmapped lookup moves by more than 1/255 when lambda moves by
    LOD_SLACK: GL lets an implementation approximate the scale factor and its log2
    (llvmpipe's log2 is piecewise linear, up to 0.044 off: test_textures_vs_gl), and the
    quad's derivatives may come from either row or column. lambda here is the float64
    one of the pixel's quad (GL-CONVENTIONS: log2 of the larger texel-space derivative)."""
    uv = raster.quad_values(texcoords)                                  # (H, W, y, x, 2)
    scale = np.array([texture.width, texture.height])
    lambdas = []
    for rows in (0, 1):
        for cols in (0, 1):
            dx = (uv[:, :, rows, 1] - uv[:, :, rows, 0]) * scale
            dy = (uv[:, :, 1, cols] - uv[:, :, 0, cols]) * scale
            rho = np.maximum(np.linalg.norm(dx, axis=-1), np.linalg.norm(dy, axis=-1))
            lambdas.append(np.log2(np.maximum(rho, 1e-30)))
    low, high = np.min(lambdas, axis=0) - LOD_SLACK, np.max(lambdas, axis=0) + LOD_SLACK
    st = raster.interpolate(texcoords)[raster.covered]
    colors = [texture.sample(st, lod[raster.covered]) for lod in (low, (low + high) / 2, high)]
    spread = np.max(colors, axis=0) - np.min(colors, axis=0)
    sensitive = np.zeros_like(raster.covered)
    sensitive[raster.covered] = np.any(spread > 1.0 / 255.0, axis=-1)
    return sensitive


def cube_tie(r: np.ndarray) -> np.ndarray:
    m = np.sort(np.abs(r), axis=-1)
    return (m[..., 2] - m[..., 1] <= CUBE_TIE * m[..., 2]) & (m[..., 2] > 0.0)


def latlong_seam(r: np.ndarray) -> np.ndarray:
    r = unit(r)
    u = np.arctan2(r[..., 1], r[..., 0]) / (2 * np.pi) % 1.0
    return (np.minimum(u, 1.0 - u) < SEAM) | (np.hypot(r[..., 0], r[..., 1]) < SEAM)


def sphere_rim(r: np.ndarray) -> np.ndarray:
    r = unit(r)
    return 2.0 * np.sqrt(r[..., 0] ** 2 + r[..., 1] ** 2 + (r[..., 2] + 1.0) ** 2) < RIM


def sphere_masks(case: Case) -> tuple[Raster, dict[str, np.ndarray]]:
    """The GL-undefined and rounding-decided pixels of a chapter 7 case (module
    docstring), from the float64 evaluation of its vertex and fragment programs."""
    mesh = sphere()
    view, model_to_world, mvp = sphere_matrices()
    attributes = mesh.attributes()
    position = attributes["position"]
    raster = Raster(position @ mvp.T, mesh.triangles, SIZE)
    n = unit(attributes["normal"] @ model_to_world[:3, :3].T)
    incident = (position @ model_to_world.T)[:, :3] - EYE
    options = dict(case.options)
    masks = {}
    if case.program == "reflection":
        if case.environment == "spheremap":
            incident, n = incident @ view[:3, :3].T, n @ view[:3, :3].T
        if options["per_fragment"]:
            r = reflect(raster.interpolate(incident), unit(raster.interpolate(n)))
        else:
            r = raster.interpolate(reflect(incident, n))
        near = {"cube": cube_tie, "latlong": latlong_seam, "spheremap": sphere_rim}
        label = {"cube": "cube_tie", "latlong": "seam", "spheremap": "rim"}[case.environment]
        if options["vertex_indices"]:
            masks[label] = raster.any_vertex(near[case.environment](reflect(incident, n)))
            if case.environment == "latlong":
                u = np.arctan2(*reflect(incident, n)[:, 1::-1].T) / (2 * np.pi) % 1.0
                spans = u[raster.triangles[np.maximum(raster.ids, 0)]]
                crossing = raster.covered & (np.ptp(spans, axis=-1) > 0.5)
                print(f"\n{crossing.sum()} pixels of triangles across the seam (wrong, as "
                      "slide 1a warns, the same in both)", end="")
        else:
            masks[label] = raster.covered & near[case.environment](r)
        return raster, masks
    if case.program == "decal":
        lod = lod_sensitive(raster, attributes["texcoord"], decal(True)) if case.mipmapped else {}
        return raster, {"lod": lod} if case.mipmapped else {}
    i, per_fragment = unit(incident), options.get("per_fragment", False)
    if per_fragment:
        n_at, i_at = unit(raster.interpolate(n)), raster.interpolate(incident)
        lookups = [reflect(i_at, n_at)]
        i_at = unit(i_at)
    elif case.program == "dispersion":
        lookups = [raster.interpolate(reflect(incident, n))]
    else:
        lookups = []
    if options.get("formula") == "small_angle":
        lookups.append(raster.interpolate(unit(i - case.uniforms["smallAngleC"] * n)))
        etas = []
    else:
        etas = np.atleast_1d(case.uniforms.get("etaRatio", ()))
    zero, critical = np.zeros_like(raster.covered), np.zeros_like(raster.covered)
    for eta in etas:
        if per_fragment:
            lookups.append(refract(i_at, n_at, eta))
            zero |= cos_t2(i_at, n_at, eta) <= 0.0
            critical |= np.abs(cos_t2(i_at, n_at, eta)) < CRITICAL
        else:
            lookups.append(raster.interpolate(refract(i, n, eta)))
            zero |= raster.all_vertices(cos_t2(i, n, eta) <= 0.0)
            zero |= np.linalg.norm(lookups[-1], axis=-1) < TINY_T
            critical |= raster.any_vertex(np.abs(cos_t2(i, n, eta)) < CRITICAL)
    tie = np.zeros_like(raster.covered)
    for r in lookups:
        tie |= cube_tie(r)
    masks = {"cube_tie": raster.covered & tie}
    if len(etas):
        masks.update(tir_zero=raster.covered & zero, critical=raster.covered & critical)
    return raster, masks


def wall_masks(case: Case) -> tuple[Raster, dict[str, np.ndarray]]:
    """The bump wall's: ties of the normalization cube map's lookups (L and h), and the
    mipmapped normal map's LOD-sensitive pixels."""
    mesh, ctx = bump_wall(), sp.Context(1, 1)
    camera(ctx, WALL_EYE, 60.0)
    mvp = ctx.get_matrix(sp.PROJECTION) @ ctx.get_matrix(sp.MODELVIEW)
    position = mesh.attributes()["position"]
    raster = Raster(position @ mvp.T, mesh.triangles, SIZE)
    masks = {}
    if case.mipmapped:
        masks["lod"] = lod_sensitive(raster, mesh.attributes()["texcoord"],
                                     bump_textures(True)["normalMap"])
    if dict(case.options)["normalize"] == "exact":
        return raster, masks
    to_light = case.all_uniforms()["lightPosition"] - position[:, :3]
    tie = cube_tie(raster.interpolate(to_light))
    if dict(case.options)["specular"]:
        half = unit(unit(to_light) + unit(WALL_EYE - position[:, :3]))
        tie |= cube_tie(raster.interpolate(half))
    return raster, {**masks, "cube_tie": raster.covered & tie}


# -- the comparison ---------------------------------------------------------------------
def silhouette(covered: np.ndarray) -> np.ndarray:
    """Pixels within one pixel (8-neighbourhood) of an uncovered one."""
    padded = np.pad(~covered, 1, constant_values=True)
    near = np.zeros_like(covered)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            near |= padded[dy:dy + covered.shape[0], dx:dx + covered.shape[1]]
    return near


@dataclass
class Comparison:
    """softpipe's image of a case against the GLSL twin's, with the masks."""

    fraction: float                    # of covered pixels within TOLERANCE
    masks: dict[str, np.ndarray]
    bad: np.ndarray                    # covered and not within TOLERANCE
    difference: np.ndarray             # (H, W) largest channel difference, of 255
    covered: np.ndarray

    @property
    def unexplained(self) -> np.ndarray:
        masked = np.zeros_like(self.bad)
        for mask in self.masks.values():
            masked |= mask
        return self.bad & ~masked

    def report(self, name: str) -> str:
        counts = ", ".join(f"{key} {int(mask.sum())} ({int((mask & self.bad).sum())} differ)"
                           for key, mask in self.masks.items())
        return (f"{name}: {100 * self.fraction:.2f}% of {self.covered.sum()} covered pixels "
                f"within {TOLERANCE}/255, max difference {self.difference[self.covered].max()}"
                f"; masked: {counts}")


def compare(case: Case, glsl_program=None) -> Comparison:
    """Draw ``case`` by softpipe and by its GLSL twin (or ``glsl_program``) and mask."""
    ours_program, twin = case.programs()
    ours, ours_covered = draw(sp.Context(SIZE, SIZE), case, ours_program)
    theirs, theirs_covered = draw(GLContext(SIZE, SIZE), case, glsl_program or twin)
    covered = ours_covered | theirs_covered
    difference = pixel_difference(ours, theirs)
    raster, masks = wall_masks(case) if case.wall else sphere_masks(case)
    inside = ours_covered & theirs_covered           # the float64 raster is the same scene
    assert not np.any((raster.covered != inside) & ~silhouette(inside))
    masks["coverage"] = ours_covered != theirs_covered
    assert not np.any(masks["coverage"] & ~silhouette(inside))
    bad = covered & (difference > TOLERANCE)
    return Comparison(float((difference <= TOLERANCE)[covered].mean()), masks, bad, difference,
                      covered)


@pytest.mark.parametrize("case", CASES, ids=lambda case: case.name)
def test_program_matches_its_glsl_twin(case: Case):
    result = compare(case)
    print("\n" + result.report(case.name))
    unexplained = result.unexplained
    assert not unexplained.any(), (
        f"{unexplained.sum()} pixels differ outside the masks, e.g. (row, col) "
        f"{np.argwhere(unexplained)[:5].tolist()}")
    assert result.fraction >= 0.995


EXACT_LOG2 = ("texture(normalMap, normalMapTexCoord)",
              "textureLod(normalMap, normalMapTexCoord, log2(max(length(dFdx(st)), "
              "length(dFdy(st)))))")


def test_mipmapped_normal_map_differs_only_by_llvmpipes_log2():
    """A fine normal map with a mip chain: where texture() picks lambda, llvmpipe's
    piecewise-linear log2 (GL lets lambda be approximated) moves the trilinear blend on
    a few % of the wall, every such pixel LOD-sensitive (measured 97.21% within 2/255,
    at most 6/255 off). The same shader with lambda = log2 of the exact quad derivatives
    (textureLod) agrees on >= 99.5% (measured 100.00%): the derivatives are the same."""
    case = bump("exact", False, mipmapped=True)
    implicit = compare(case)
    print("\n" + implicit.report(case.name + " texture()"))
    assert not implicit.unexplained.any()
    assert implicit.difference[implicit.covered].max() <= 8
    twin = case.programs()[1]
    assert EXACT_LOG2[0] in twin.fragment_source
    fragment = twin.fragment_source.replace(*EXACT_LOG2).replace(
        "void main() {", "void main() {\n    vec2 st = normalMapTexCoord * "
        "vec2(textureSize(normalMap, 0));")
    exact = compare(case, GLSLProgram(twin.vertex_source, fragment))
    print(exact.report(case.name + " textureLod(exact log2)"))
    assert exact.fraction >= 0.995 and not exact.unexplained.any()
