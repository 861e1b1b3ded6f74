"""The reflection programs against an analytic ray-traced mirror sphere (ray-sphere
intersection per pixel, exact reflection, the same cube-map sampling), and the lecture's
claims about their variants: per-fragment R is better than per-vertex R near the
silhouette; lat-long indices per vertex go wrong across the seam."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import softpipe as sp
from softpipe.programs import reflection_program
from softpipe.textures import (
    checker_decal,
    cube_to_latlong,
    cube_to_sphere_map,
    normalization_cube_map,
)
from softpipe.transforms import look_at, perspective
from tests.conftest import environment_cube, eye_rays, set_camera, unit_sphere_hit

SIZE = 256
EYE = np.array([0.3, 0.8, 3.2])
FOVY = 40.0


@pytest.fixture(scope="module")
def cube():
    return environment_cube(128)


@pytest.fixture(scope="module")
def icosphere():
    sphere = trimesh.creation.icosphere(subdivisions=5)                # 20,480 triangles
    vertices = sphere.vertices / np.linalg.norm(sphere.vertices, axis=1, keepdims=True)
    return sp.Mesh(vertices, sphere.faces, normals=vertices)


def render(mesh, program, environment, basis=None) -> np.ndarray:
    ctx = sp.Context(SIZE, SIZE, hdr=True)
    ctx.clear_color(0.0, 0.0, 0.0, 1.0)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.enable(sp.DEPTH_TEST)
    set_camera(ctx, EYE, FOVY)
    uniforms = {"modelToWorld": np.eye(4), "eyePositionW": EYE, "reflectivity": 1.0}
    if basis is not None:
        uniforms["sphereMapBasis"] = basis
    ctx.draw(mesh, program, uniforms=uniforms,
             textures={"decalMap": checker_decal(8, 2), "environmentMap": environment})
    return ctx.read_pixels_float()[::-1].astype(np.float64)     # row j = window y


def exact_reflection() -> np.ndarray:
    """(H, W, 3) exact R per pixel (zero where the ray misses): see :func:`ray_traced`."""
    return _trace()[0]


def ray_traced(cube) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The reference image (H, W, 4): cube.sample(R) of the exact R, black where the ray
    misses; the hit mask; n.(-d) per pixel (how grazing the view is)."""
    r, hit, facing = _trace()
    image = np.zeros((SIZE, SIZE, 4))
    image[..., 3] = 1.0
    image[hit] = cube.sample(r[hit])
    return image, hit, facing


def _trace() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per pixel centre: the eye ray (GL's inverse projection and view), its hit on the unit
    sphere, R = d - 2 (n.d) n exactly. Returns R, the hit mask and n.(-d)."""
    camera = perspective(FOVY, 1.0, 0.5, 10.0) @ look_at(EYE, (0, 0, 0), (0, 1, 0))
    d = eye_rays(camera, EYE, SIZE, SIZE)                 # [j, i]: window y up
    hit, n = unit_sphere_hit(EYE, d)
    r = np.where(hit[..., None], d - 2.0 * np.sum(n * d, axis=-1, keepdims=True) * n, 0.0)
    return r, hit, -np.sum(n * d, axis=-1)


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    return float(10.0 * np.log10(1.0 / np.mean((a[..., :3] - b[..., :3]) ** 2)))


def test_per_fragment_reflection_matches_the_ray_traced_sphere(cube, icosphere):
    """PSNR >= 40 dB over the pixels both cover; the per-vertex version is worse overall
    and at the silhouette. Most of the silhouette's error is the polygon itself (a
    facet's hit point is not the sphere's), which both variants share."""
    reference, hit, facing = ray_traced(cube)
    per_fragment = render(icosphere, reflection_program(per_fragment=True), cube)
    per_vertex = render(icosphere, reflection_program(per_fragment=False), cube)
    drawn = np.any(per_fragment[..., :3] > 0.0, axis=-1)
    both = hit & drawn
    assert (hit ^ drawn).sum() < 0.002 * hit.sum()         # the polygon's silhouette only
    silhouette = both & (facing < 0.3)
    scores = {name: (psnr(image[both], reference[both]),
                     psnr(image[silhouette], reference[silhouette]))
              for name, image in (("per fragment", per_fragment), ("per vertex", per_vertex))}
    for name, (overall, rim) in scores.items():
        print(f"{name}: PSNR {overall:.1f} dB (silhouette {rim:.1f}) over {both.sum()} "
              f"pixels, {silhouette.sum()} at the silhouette")
    assert scores["per fragment"][0] >= 40.0
    assert scores["per vertex"][0] < scores["per fragment"][0] - 0.5
    assert scores["per vertex"][1] < scores["per fragment"][1]


def test_per_vertex_reflection_vectors_are_further_off(icosphere):
    """The reflection vector itself, read back through a cube map that stores each
    direction ((R + 1) / 2, 256 x 256 faces, unquantized): its angle to the exact R of
    the ray-traced sphere, per band of n.v. Per vertex is further off in every band."""
    directions = normalization_cube_map(256, quantize=False)
    _, hit, facing = ray_traced(directions)
    exact = exact_reflection()
    errors = {}
    for per_fragment in (True, False):
        image = render(icosphere, reflection_program(per_fragment=per_fragment), directions)
        drawn = np.any(image[..., :3] > 0.0, axis=-1)
        r = image[..., :3] * 2.0 - 1.0
        r /= np.maximum(np.linalg.norm(r, axis=-1, keepdims=True), 1e-300)
        angle = np.degrees(np.arccos(np.clip(np.sum(r * exact, axis=-1), -1.0, 1.0)))
        bands = [hit & drawn & (facing >= lo) & (facing < hi)
                 for lo, hi in ((0.0, 0.3), (0.3, 0.6), (0.6, 1.01))]
        errors[per_fragment] = [float(np.mean(angle[band])) for band in bands]
        print(f"per {'fragment' if per_fragment else 'vertex'}: mean angle to the exact R "
              f"(degrees) for n.v < 0.3, 0.3..0.6, >= 0.6: "
              f"{', '.join(f'{e:.3f}' for e in errors[per_fragment])}")
    assert all(v > 1.05 * f for v, f in zip(errors[False], errors[True], strict=True))
    assert errors[True][0] > errors[True][2]          # hardest at the silhouette, both ways


def test_latlong_indices_per_vertex_break_at_the_seam(cube):
    """Interpolating (u, v) per vertex is wrong exactly where a triangle's vertices map
    across u = 0 (the seam, +X) and near the poles; per fragment, the lat-long image
    agrees with the cube map's except there (the map's own resampling error)."""
    mesh = sp.shapes.uv_sphere(1.0, 24, 48)
    latlong = cube_to_latlong(cube, 512, 256)
    cube_image = render(mesh, reflection_program("cube", per_fragment=True), cube)
    fragment = render(mesh, reflection_program("latlong", per_fragment=True), latlong)
    indices = render(mesh, reflection_program("latlong", vertex_indices=True), latlong)
    per_fragment_error = np.abs(fragment - cube_image)[..., :3].max(axis=-1)
    indices_error = np.abs(indices - cube_image)[..., :3].max(axis=-1)
    assert np.mean(per_fragment_error > 0.1) < 0.005
    assert np.mean(indices_error > 0.1) > 5 * max(np.mean(per_fragment_error > 0.1), 1e-4)


def test_sphere_map_is_right_for_the_view_it_was_made_for(cube, icosphere):
    """A sphere map made for the current view (basis = the view's upper 3x3) gives the
    cube map's image; one made for another view (the identity basis: a viewer on +z)
    does not: the slide's view dependence."""
    view = look_at(EYE, (0, 0, 0), (0, 1, 0))[:3, :3]
    cube_image = render(icosphere, reflection_program("cube", per_fragment=True), cube)
    matched = render(icosphere, reflection_program("spheremap", per_fragment=True),
                     cube_to_sphere_map(cube, 512, basis=view), basis=view)
    stale = render(icosphere, reflection_program("spheremap", per_fragment=True),
                   cube_to_sphere_map(cube, 512), basis=view)
    covered = np.any(cube_image[..., :3] > 0.0, axis=-1)
    matched_psnr = psnr(matched[covered], cube_image[covered])
    stale_psnr = psnr(stale[covered], cube_image[covered])
    print(f"sphere map for this view: {matched_psnr:.1f} dB; for another view: "
          f"{stale_psnr:.1f} dB")
    assert matched_psnr > 30.0
    assert stale_psnr < matched_psnr - 10.0


@pytest.mark.parametrize("kwargs, message", [
    ({"environment": "box"}, "environment"),
    ({"environment": "cube", "vertex_indices": True}, "vertex_indices"),
    ({"environment": "latlong", "per_fragment": True, "vertex_indices": True},
     "vertex_indices"),
])
def test_bad_variants_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        reflection_program(**kwargs)
