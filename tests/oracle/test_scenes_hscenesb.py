"""hscenesb's golden scenes (environment maps, mip levels, refraction, Fresnel and
dispersion, bump mapping): each builds, renders, exports bit-identically, and shows its
effect where an independent float64 ray cast of the same view (a unit sphere or a plane,
the Cg formulas written again in NumPy) says it must be."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from softpipe.oracle.bundle import export_scene, load_scene
from softpipe.oracle.replay import render
from softpipe.oracle.scenes import SCENES, bump, environment_maps, mipmaps, refraction
from tests.conftest import require_gl

MODULES = ("environment_maps", "mipmaps", "refraction", "bump")
NAMES = [name for name, make in SCENES.items() if make.__module__.rsplit(".", 1)[-1] in MODULES]


@functools.cache
def picture(name: str) -> np.ndarray:
    """The scene's softpipe image, (H, W, 3) floats in [0, 1], top row first."""
    return render(SCENES[name]()).rgb8 / 255.0


# -- the independent view: rays through the pixel centres ------------------------------
def rays(eye, center=(0.0, 0.0, 0.0), fovy=40.0, size=96):
    """(H, W, 3) unit directions from ``eye`` through each pixel centre (gluLookAt with up
    +y and gluPerspective, written again)."""
    eye, center = np.asarray(eye, float), np.asarray(center, float)
    f = (center - eye) / np.linalg.norm(center - eye)
    s = np.cross(f, [0.0, 1.0, 0.0])
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    x = (2 * (np.arange(size) + 0.5) / size - 1)[None, :, None]
    y = (1 - 2 * (np.arange(size) + 0.5) / size)[:, None, None]
    t = np.tan(np.radians(fovy) / 2)
    d = f + t * (x * s + y * u)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def unit_sphere_hits(eye, fovy=40.0):
    """(hit mask, incident I, normal N = hit point) of the rays on the unit sphere."""
    eye = np.asarray(eye, float)
    d = rays(eye, fovy=fovy)
    b = d @ eye
    disc = b * b - (eye @ eye - 1.0)
    hit = disc > 0
    t = -b - np.sqrt(np.where(hit, disc, 0.0))
    point = eye + t[..., None] * d
    return hit, d, point


def plane_hits(eye, center, fovy, half):
    """(hit mask, incident I, point) of the rays on the square |x|, |y| <= half of z = 0."""
    eye = np.asarray(eye, float)
    d = rays(eye, center, fovy)
    t = -eye[2] / np.where(d[..., 2] == 0, 1e-30, d[..., 2])
    point = eye + t[..., None] * d
    hit = (t > 0) & (np.abs(point[..., 0]) < half) & (np.abs(point[..., 1]) < half)
    return hit, d, point


def dot(a, b):
    return np.sum(a * b, axis=-1, keepdims=True)


def reflect(i, n):
    return i - 2 * dot(i, n) * n


def refract(i, n, eta):
    cos_i = -dot(i, n)
    c2 = 1 - eta * eta * (1 - cos_i * cos_i)
    return (eta * i + (eta * cos_i - np.sqrt(np.abs(c2))) * n) * (c2 > 0), c2[..., 0]


def sample(texture, points):
    shape = points.shape[:-1]
    return texture.sample(points.reshape(-1, points.shape[-1]))[:, :3].reshape(*shape, 3)


def sphere_texcoords(n):
    """common.icosphere's (s, t) by longitude and latitude, of unit normals n."""
    return np.stack([np.arctan2(n[..., 0], n[..., 2]) / (2 * np.pi) + 0.5,
                     np.arccos(np.clip(-n[..., 1], -1, 1)) / np.pi], axis=-1)


def agreeing(image, expected, where, tolerance):
    """The fraction of pixels ``where`` whose colour is within ``tolerance`` of expected."""
    close = np.abs(image - expected).max(axis=-1) <= tolerance
    return close[where].mean()


def face_index(colors):
    """The face (0..5) whose colour's hue each colour has (brightness divided out)."""
    hue = colors / np.maximum(colors.max(axis=-1, keepdims=True), 1e-6)
    faces = environment_maps.FACE_COLORS / environment_maps.FACE_COLORS.max(-1, keepdims=True)
    return np.argmin(np.abs(hue[..., None, :] - faces).sum(-1), axis=-1)


def major_face(r):
    axis = np.argmax(np.abs(r), axis=-1)
    negative = np.take_along_axis(r, axis[..., None], -1)[..., 0] < 0
    return 2 * axis + negative


# -- every scene ------------------------------------------------------------------------
@pytest.mark.parametrize("name", NAMES)
def test_scene_is_valid_and_renders(name):
    scene = SCENES[name]()
    assert scene.name == name and scene.description and scene.probes
    assert 64 <= scene.width <= 128 and 64 <= scene.height <= 128
    image = picture(name)
    assert image.shape == (scene.height, scene.width, 3)
    background = image[0, 0]
    assert (np.abs(image - background).max(-1) > 0.05).mean() > 0.2    # a large subject


def test_exported_bundles_render_bit_identically(tmp_path):
    for name in NAMES:
        scene = SCENES[name]()
        export_scene(scene, tmp_path / name)
        loaded, reference = load_scene(tmp_path / name)
        again = render(loaded).rgba32f
        assert np.array_equal(again, render(scene).rgba32f), name
        assert np.array_equal(again, reference.rgba32f), name


# -- the effects ------------------------------------------------------------------------
@pytest.mark.parametrize("name, eye, least", [
    ("cube-faces-nearest", environment_maps.CORNER_EYE, 0.97),
    ("cube-faces-linear", environment_maps.FRONT_EYE, 0.93)])
def test_each_pixel_shows_the_face_of_its_reflected_direction(name, eye, least):
    hit, i, n = unit_sphere_hits(eye)
    inner = hit & (-dot(i, n)[..., 0] > 0.3)
    expected = major_face(reflect(i, n))
    assert set(np.unique(expected[hit])) == set(range(6))              # all six faces
    assert (face_index(picture(name)) == expected)[inner].mean() >= least


def test_the_corner_tie_is_at_the_centre():
    image = picture("cube-faces-nearest")
    around = {int(face_index(image[47 + dy, 47 + dx])) for dy in (-3, 3) for dx in (-3, 3)}
    assert {0, 2, 4} <= around                                  # +X, +Y, +Z meet there


def latlong_u(r):
    return (np.arctan2(r[..., 1], r[..., 0]) / (2 * np.pi)) % 1.0


@pytest.mark.parametrize("name, least", [("latlong-seam-per-fragment", 0.95),
                                         ("latlong-seam-per-vertex", 0.9)])
def test_lat_long_red_is_u_of_the_reflected_direction(name, least):
    hit, i, n = unit_sphere_hits(environment_maps.LATLONG_EYE)
    r = reflect(i, n)
    r /= np.linalg.norm(r, axis=-1, keepdims=True)
    u = latlong_u(r)
    away = hit & (-dot(i, n)[..., 0] > 0.3) & (np.minimum(u, 1 - u) > 0.04) & (
        np.abs(r[..., 2]) < 0.95)
    assert away.sum() > 2000
    red = picture(name)[..., 0]
    assert (np.abs(red - u) < 0.05)[away].mean() >= least


def test_vertex_indices_go_wrong_along_the_seam_and_at_the_pole():
    hit, i, n = unit_sphere_hits(environment_maps.LATLONG_EYE)
    r = reflect(i, n)
    r /= np.linalg.norm(r, axis=-1, keepdims=True)
    u = latlong_u(r)
    near = (np.minimum(u, 1 - u) < 0.12) | (np.abs(r[..., 2]) > 0.9)
    wrong = np.abs(picture("latlong-seam-vertex-indices")
                   - picture("latlong-seam-per-fragment")).max(-1) > 0.15
    assert wrong.sum() > 30 and (wrong & near).sum() >= 0.85 * wrong.sum()


@pytest.mark.parametrize("name", ["spheremap-rim-per-fragment", "spheremap-rim-per-vertex"])
def test_sphere_map_faces_away_from_the_rim_and_the_rim_ring_mixes_them(name):
    hit, i, n = unit_sphere_hits(environment_maps.FRONT_EYE)
    r = reflect(i, n)
    r /= np.linalg.norm(r, axis=-1, keepdims=True)
    f = environment_maps.spheremap_basis()[2]
    toward_singular = r @ -f
    image = face_index(picture(name))
    plain = hit & (toward_singular < 0.3) & (-dot(i, n)[..., 0] > 0.3)
    assert (image == major_face(r))[plain].mean() >= 0.85
    ring = hit & (toward_singular > np.cos(np.radians(25)))
    assert ring.sum() > 40 and len(set(image[ring])) >= 4       # the map's edge meets there


@pytest.mark.parametrize("name", ["mip-floor-linear", "mip-floor-nearest"])
def test_the_floor_is_sharp_near_and_the_average_far(name):
    """Magnified squares near the eye show the checker's two colours; far away, where a
    square is much smaller than a pixel, the top levels' average (the colours' mean)."""
    image = picture(name)
    colors = np.array([[0.9, 0.9, 0.85], [0.25, 0.3, 0.45]])
    d = rays(mipmaps.EYE, mipmaps.HORIZON, 50.0)
    t = -mipmaps.EYE[1] / np.minimum(d[..., 1], -1e-12)         # the floor y = 0
    ground = mipmaps.EYE + t[..., None] * d
    on_floor = (d[..., 1] < 0) & (np.abs(ground[..., 0]) < mipmaps.FLOOR_HALF - 1) & (
        ground[..., 2] > -mipmaps.FLOOR_HALF + 1)
    near, far = on_floor & (t < 3.0), on_floor & (t > 14.0)
    which = np.abs(image[..., None, :] - colors).max(-1)
    assert near.sum() > 1000 and (which.min(-1) < 0.03)[near].mean() > 0.5
    assert {0, 1} <= set(which.argmin(-1)[near & (which.min(-1) < 0.03)])
    assert far.sum() > 200
    assert (np.abs(image - colors.mean(0)).max(-1) < 0.04)[far].mean() > 0.9


def decal_and_environment(texcoord, direction, amount, environment):
    decal = sample(SCENES["refraction-tir-cg"]().textures["decal"], texcoord)
    return decal + amount * (sample(environment, direction) - decal)


@pytest.mark.parametrize("name", ["refraction-tir-cg", "refraction-tir-slide"])
def test_the_tir_ring_is_where_sin_i_exceeds_one_over_eta(name):
    hit, i, n = unit_sphere_hits(environment_maps.FRONT_EYE)
    t, cos_t2 = refract(i, n, refraction.BUBBLE)
    st = sphere_texcoords(n)
    env = environment_maps.face_cube("LINEAR")
    zero = np.broadcast_to([0.0, 0.0, 1.0], t.shape)              # softpipe's T = 0 lookup
    expected = np.where((cos_t2 > 0)[..., None],
                        decal_and_environment(st, t, refraction.TRANSMITTANCE, env),
                        decal_and_environment(st, zero, refraction.TRANSMITTANCE, env))
    ring, disc = hit & (cos_t2 < -0.05), hit & (cos_t2 > 0.05)
    assert ring.sum() > 1000 and disc.sum() > 1000
    image = picture(name)
    assert agreeing(image, expected, ring, 0.06) > 0.8
    assert agreeing(image, expected, disc, 0.06) > 0.8


def test_grazing_refraction_and_the_formulas():
    hit, i, point = plane_hits(refraction.GRAZING_EYE, (0.0, -0.4, 0.0), 50.0, 2.0)
    n = np.broadcast_to([0.0, 0.0, 1.0], i.shape)
    cos_i = -dot(i, n)[..., 0]
    assert hit.sum() > 2500 and np.degrees(np.arccos(cos_i[hit])).max() > 80
    t, _ = refract(i, n, refraction.GLASS)
    st = (point[..., :2] + 2.0) / 4.0
    env = SCENES["refraction-grazing-cg"]().textures["environment"]
    expected = decal_and_environment(st, t, refraction.TRANSMITTANCE, env)
    cg, slide = picture("refraction-grazing-cg"), picture("refraction-grazing-slide")
    assert agreeing(cg, expected, hit, 0.04) > 0.9
    assert np.abs(cg - slide).max() <= 1 / 255 + 1e-9            # the same vector
    small = picture("refraction-grazing-small-angle")
    assert agreeing(small, expected, hit, 0.04) < agreeing(cg, expected, hit, 0.04) - 0.05


def dispersion_expected(eye, factor):
    hit, i, n = unit_sphere_hits(eye)
    env = environment_maps.face_cube("LINEAR", cells=8, grey=True)
    reflected = sample(env, reflect(i, n))
    refracted = np.stack([sample(env, refract(i, n, eta)[0])[..., k]
                          for k, eta in enumerate(refraction.DISPERSION)], axis=-1)
    f = factor(i, n)[..., None]
    return hit, -dot(i, n)[..., 0], refracted + f * (reflected - refracted)


def empirical(i, n):
    bias, scale, power = (refraction.FRESNEL[k] for k in
                          ("fresnelBias", "fresnelScale", "fresnelPower"))
    return bias + scale * np.maximum(1 + dot(i, n)[..., 0], 0) ** power


def exact(i, n):
    eta = refraction.DISPERSION[1]
    cos_i = -dot(i, n)[..., 0]
    c2 = 1 - eta * eta * (1 - cos_i ** 2)
    cos_t = np.sqrt(np.maximum(c2, 0))
    rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    rp = (eta * cos_t - cos_i) / (eta * cos_t + cos_i)
    return np.where(c2 > 0, (rs ** 2 + rp ** 2) / 2, 1.0)


@pytest.mark.parametrize("name, factor, least", [
    ("dispersion-per-fragment", empirical, 0.85), ("fresnel-empirical", empirical, 0.6),
    ("fresnel-clamped", lambda i, n: np.clip(empirical(i, n), 0, 1), 0.6),
    ("fresnel-exact", exact, 0.6)])
def test_fresnel_and_dispersion_match_the_formulas(name, factor, least):
    hit, cos_i, expected = dispersion_expected(environment_maps.FRONT_EYE, factor)
    image = picture(name)
    assert agreeing(image, expected, hit & (cos_i > 0.2), 0.06) >= least
    centre, rim = hit & (cos_i > 0.97), hit & (cos_i < 0.35)
    assert centre.sum() > 50 and rim.sum() > 300
    assert agreeing(image, expected, centre, 0.06) > 0.8             # normal incidence


def test_dispersion_splits_the_channels_in_order():
    """Blue bends most: where the three refracted directions see different checker
    squares the channels differ (the fringes), over many pixels."""
    image = picture("dispersion-per-fragment")
    hit, _, _ = unit_sphere_hits(environment_maps.FRONT_EYE)
    spread = image.max(-1) - image.min(-1)
    assert (spread > 0.3)[hit].sum() > 300


def bump_expected(normalize_exact, specular):
    hit, i, point = plane_hits(bump.EYE, (0.0, 0.0, 0.0), 60.0, 1.0)
    st = (point[..., :2] + 1.0) / 2.0
    normal = 2 * sample(bump.bumps(), st) - 1
    light = np.asarray(bump.LIGHT) - point
    light /= np.linalg.norm(light, axis=-1, keepdims=True)
    diffuse = dot(normal, light)[..., 0]
    if not specular:
        return hit, np.repeat(np.clip(diffuse, 0, 1)[..., None], 3, -1)
    to_eye = np.asarray(bump.EYE) - point
    half = light + to_eye / np.linalg.norm(to_eye, axis=-1, keepdims=True)
    half /= np.linalg.norm(half, axis=-1, keepdims=True)
    lit = bump.LIGHTING
    nh = np.maximum(dot(normal, half)[..., 0], 0) ** lit["shininess"] * (diffuse > 0)
    color = (np.asarray(lit["diffuseColor"]) * (lit["ambient"] + np.maximum(diffuse, 0))[..., None]
             + np.asarray(lit["specularColor"]) * nh[..., None])
    return hit, np.clip(color, 0, 1)


@pytest.mark.parametrize("name, tolerance", [
    ("bump-exact-diffuse", 0.03), ("bump-cube-diffuse", 0.05),
    ("bump-exact-specular", 0.03), ("bump-cube-specular", 0.06)])
def test_bump_wall_is_the_normal_map_lit(name, tolerance):
    hit, expected = bump_expected("exact" in name, "specular" in name)
    assert hit.sum() > 3000
    assert agreeing(picture(name), expected, hit, tolerance) > 0.9


GL_DIFFERING = {"mip-floor-nearest": 250, "mip-floor-linear": 10}
"""Pixels beyond 2/255 allowed on llvmpipe (measured 164 and 5): where lambda crosses a
level boundary (NEAREST_MIPMAP_NEAREST) or moves the trilinear blend, llvmpipe's
approximate log2 (GL 4.6 8.14.1 lets the scale factor be approximated) picks another
level; every other scene agrees to 1/255."""


@pytest.mark.parametrize("name", NAMES)
def test_the_gl_twin_draws_the_same_picture(name):
    require_gl()
    from softpipe.gl import GLDevice
    ours = render(SCENES[name]()).rgb8.astype(int)
    theirs = render(SCENES[name](), device=GLDevice).rgb8.astype(int)
    assert (np.abs(ours - theirs).max(-1) > 2).sum() <= GL_DIFFERING.get(name, 0)
