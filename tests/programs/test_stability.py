"""The stiff and extreme inputs of the lecture's programs (issue 4, "Stability";
docs/stability.md), each a test.

Every case is checked against a float64 NumPy evaluation of the same formula, written
out here again, with its tolerance and the reason for it; the program-level cases are
also drawn into a 32x32 HDR context (``read_pixels_float`` shows NaN and inf as they
are), whose every pixel must be finite and the colour the reference predicts.

To control I and N exactly, the chapter 7 programs draw a screen-filling quad whose
``modelToWorld`` has the linear part ``[0 | 0 | n]`` and no translation: every vertex
lands on the world origin and the quad's normal (0, 0, s) becomes s n, so I = -eye and
N = normalize(s n) at all four vertices and every fragment sees the same values (up to
the interpolation's rounding). The environment is an unquantized normalization cube
map, whose colour (d + 1) / 2 changes smoothly with the direction d, so a wrong vector
shows as a wrong colour.
"""

import math

import numpy as np
import pytest

import softpipe as sp
from softpipe import cg
from softpipe.programs.bump import bump_program, cube_normalized, diffuse_specular
from softpipe.programs.dispersion import dispersion_program
from softpipe.programs.reflection import reflection_program
from softpipe.programs.refraction import refraction_program
from softpipe.shapes import uv_sphere, wall
from softpipe.textures import Texture2D
from softpipe.textures.envmaps import cube_to_latlong, cube_to_sphere_map, normalization_cube_map
from softpipe.textures.latlong import latlong_coords
from softpipe.textures.normal_maps import normal_map_from_height
from softpipe.textures.spheremap import sphere_map_coords
from tests import conftest

SIZE = 32
ENV = normalization_cube_map(16, quantize=False)
DECAL = Texture2D(np.full((2, 2, 3), 0.25))
LATLONG = cube_to_latlong(ENV, 64, 32)
SPHERE = cube_to_sphere_map(ENV, 64)
NORMALIZE_CUBE = normalization_cube_map(32, quantize=False)
DECAL_COLOR = np.array([0.25, 0.25, 0.25, 1.0])
Z = np.array([0.0, 0.0, 1.0])

IMAGE_TOL = 1e-6
"""Pixels against the reference colour: the HDR buffer stores float32 (half an ulp at
1 is 6e-8) and interpolating equal varyings costs a few float64 roundings, which the
environment's colour (about 0.5 per radian) does not magnify; 1e-6 is ~15 float32 ulps,
while a vector off by 1e-4 rad or one texel off fails."""
VECTOR_TOL = 1e-13
"""Unit vectors from softpipe's compiled code against NumPy: a handful of roundings of
numbers <= 1 in another order (and normalization by the largest component first), so
within ~10 ulps of 1 (2e-15); a wrong formula is off by > 1e-3."""


# -- references: the slides' formulas in float64 NumPy ---------------------------------

def normalize64(v):
    v = np.asarray(v, dtype=np.float64)
    length = np.linalg.norm(v)
    return v / length if length > 0 else np.zeros(3)


def reflect64(i, n):
    return i - 2.0 * np.dot(n, i) * n


def refract_cg64(i, n, eta):
    """Cg's refract exactly as written (cosT2 = 1 - eta^2 (1 - cosI^2))."""
    cos_i = -np.dot(i, n)
    cos_t2 = 1.0 - eta * eta * (1.0 - cos_i * cos_i)
    t = eta * i + (eta * cos_i - np.sqrt(abs(cos_t2))) * n
    return t * (cos_t2 > 0.0)


def refract_slide64(i, n, r, guarded=True):
    """The slide's t = r i + (w - k) n; unguarded, sqrt of a negative radicand is NaN."""
    w = -np.dot(i, n) * r
    radicand = 1.0 + (w - r) * (w + r)
    if guarded and not radicand > 0.0:
        return np.zeros(3)
    with np.errstate(invalid="ignore"):
        k = np.sqrt(radicand)
    return r * i + (w - k) * n


def refract_small64(i, n, c):
    return normalize64(i - c * n)


def fresnel_empirical64(i, n, bias, scale, power, clamp=False, guarded=True):
    base = 1.0 + np.dot(i, n)
    if guarded:
        base = max(base, 0.0)
    with np.errstate(invalid="ignore"):
        value = bias + scale * np.power(base, power)
    return min(max(value, 0.0), 1.0) if clamp else value


def fresnel_exact64(i, n, eta):
    cos_i = min(abs(np.dot(i, n)), 1.0)
    cos_t2 = 1.0 - eta * eta * (1.0 - cos_i * cos_i)
    if not cos_t2 > 0.0:
        return 1.0
    cos_t = math.sqrt(cos_t2)
    rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    rp = (eta * cos_t - cos_i) / (eta * cos_t + cos_i)
    return 0.5 * (rs * rs + rp * rp)


def latlong64(r):
    """Blinn-Newell (u, v) with atan2 and the arccos argument clamped (slide 1a's notes)."""
    x, y, z = normalize64(r) if np.any(r) else Z
    u = math.atan2(y, x) / (2.0 * math.pi)
    u = u + 1.0 if u < 0.0 else u
    return (0.0 if u >= 1.0 else u), math.acos(min(max(-z, -1.0), 1.0)) / math.pi


def sphere64(r):
    """GL_SPHERE_MAP's (s, t); (1, 1/2) at the singular r = (0, 0, -1)."""
    x, y, z = normalize64(r) if np.any(r) else Z
    m = 2.0 * math.sqrt(x * x + y * y + (z + 1.0) ** 2)
    return (1.0, 0.5) if m == 0.0 else (x / m + 0.5, y / m + 0.5)


def env(direction):
    return ENV.sample(np.asarray(direction, dtype=np.float64).reshape(1, 3))[0]


def incident(theta):
    """The unit direction at angle theta to the normal +z, coming down onto the surface."""
    return np.array([math.sin(theta), 0.0, -math.cos(theta)])


def grazing(dot):
    """A unit incident vector with I.N = ``dot`` for N = +z, exactly."""
    return np.array([math.sqrt(1.0 - dot * dot), 0.0, dot])


# -- drawing ----------------------------------------------------------------------------

def quad(normal_length=1.0):
    """The screen-filling quad, its normals (0, 0, ``normal_length``), (u, v) 0 to 1."""
    return conftest.quad(normals=np.tile([0.0, 0.0, normal_length], (4, 1)),
                         texcoords=[[0, 0], [1, 0], [1, 1], [0, 1]])


def at_origin(incident_vector, normal, **uniforms):
    """Uniforms putting every vertex at the world origin with normal ``normal``, seen
    along ``incident_vector`` (I = origin - eye = incident_vector exactly)."""
    model_to_world = np.zeros((4, 4))
    model_to_world[:3, 2] = normal
    model_to_world[3, 3] = 1.0
    return {"modelToWorld": model_to_world,
            "eyePositionW": -np.asarray(incident_vector, dtype=np.float64), **uniforms}


def vertex_varyings(program, mesh, uniforms):
    """The vertex program's varyings for ``mesh``, as a draw would compute them."""
    ctx = sp.Context(4, 4)
    return program.vertex(sp.as_mesh(mesh).attributes(), ctx.draw_uniforms(uniforms)).varyings


def draw(program, mesh, uniforms, textures):
    """The image (top row first, float32 RGBA) of ``mesh`` drawn into a fresh HDR context
    cleared to NaN-free -1; every pixel must be finite."""
    ctx = sp.Context(SIZE, SIZE, hdr=True)
    ctx.clear_color(-1.0, -1.0, -1.0, -1.0)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    ctx.draw(mesh, program=program, uniforms=uniforms, textures=textures)
    image = ctx.read_pixels_float()
    assert np.all(np.isfinite(image)), "NaN or inf in the image"
    return image


def assert_image(image, expected, tol=IMAGE_TOL):
    """Every pixel is ``expected`` (so the quad covered them all) within ``tol``."""
    error = np.abs(image - np.asarray(expected, dtype=np.float64)).max()
    assert error <= tol, f"max pixel error {error:.3g} > {tol:.3g}"


def rows_equal(rows, expected, tol):
    """All vertices carry ``expected`` (the quad's four vertices are alike)."""
    rows = np.asarray(rows, dtype=np.float64)
    assert np.all(np.isfinite(rows))
    error = np.abs(rows - np.asarray(expected, dtype=np.float64)).max()
    assert error <= tol, f"max error {error:.3g} > {tol:.3g}: {rows[0]} vs {expected}"


# -- reflection: grazing incidence, odd normals ------------------------------------------

REFLECTION_CASES = [   # (id, I (not normalized, as C7E1v), N direction, normal length)
    ("grazing I.N=-1e-7", 3.0 * grazing(-1e-7), Z, 1.0),
    ("grazing I.N=-1e-300", 3.0 * grazing(-1e-300), Z, 1.0),
    ("grazing I.N=0", 3.0 * grazing(0.0), Z, 1.0),
    ("grazing I.N=+1e-7", 3.0 * grazing(1e-7), Z, 1.0),
    ("head-on", np.array([0.0, 0.0, -2.0]), Z, 1.0),
    ("normal length 0", np.array([0.3, -0.4, -2.0]), normalize64([1, 2, 3]), 0.0),
    ("normal length 1e-20", np.array([0.3, -0.4, -2.0]), normalize64([1, 2, 3]), 1e-20),
    ("normal length 1e20", np.array([0.3, -0.4, -2.0]), normalize64([1, 2, 3]), 1e20),
    ("back-facing normal", np.array([0.3, -0.4, -2.0]), -normalize64([1, 2, 3]), 1.0),
    ("eye on the surface (I = 0)", np.zeros(3), Z, 1.0),
]


@pytest.mark.parametrize("per_fragment", [False, True], ids=["per-vertex", "per-fragment"])
@pytest.mark.parametrize("name, i, n, length", REFLECTION_CASES,
                         ids=[c[0] for c in REFLECTION_CASES])
def test_reflection(name, i, n, length, per_fragment):
    program = reflection_program(per_fragment=per_fragment)
    uniforms = at_origin(i, n, reflectivity=0.75)
    normal = normalize64(n * length) if length > 0 else np.zeros(3)
    r = reflect64(i, normal)            # a zero normal reflects nothing: R = I
    varyings = vertex_varyings(program, quad(length), uniforms)
    if per_fragment:
        rows_equal(varyings["N"], normal, VECTOR_TOL)
        rows_equal(varyings["I"], i, 0.0)
    else:                               # |R| = |I| <= 3: scaled tolerance
        rows_equal(varyings["R"], r, 3 * VECTOR_TOL)
    image = draw(program, quad(length), uniforms,
                 {"decalMap": DECAL, "environmentMap": ENV})
    assert_image(image, DECAL_COLOR + 0.75 * (env(r) - DECAL_COLOR))


def test_zero_vector_lookup_is_the_centre_of_plus_z():
    """R = 0 (eye on the surface) and T = 0 (TIR) look up the zero vector: GL leaves it
    undefined, softpipe reads +Z's centre (docs/pipeline.md), i.e. the direction +z."""
    assert np.array_equal(env(np.zeros(3)), env(Z))


# -- refraction: critical angle, eta = 1, extreme ratios, total internal reflection ------

CRITICAL = math.asin(1.0 / 1.5)        # glass (n = 1.5) to air: eta = 1.5
REFRACTION_CASES = [   # (id, I (unit), N, eta, tolerance of T and why)
    # well-conditioned: cosT2 >= ~0.1, only roundings of unit quantities
    ("grazing I.N=-1e-7", grazing(-1e-7), Z, 1 / 1.5, VECTOR_TOL),
    ("grazing I.N=0", grazing(0.0), Z, 1 / 1.5, VECTOR_TOL),
    ("grazing I.N=+1e-7", grazing(1e-7), Z, 1 / 1.5, VECTOR_TOL),
    ("head-on", incident(0.0), Z, 1 / 1.5, VECTOR_TOL),
    ("back-facing normal", incident(0.3), -Z, 1 / 1.5, VECTOR_TOL),
    # near the critical angle T = ... - sqrt(cosT2) N: a rounding d of cosT2 (<= 1e-15 in
    # either order) moves T by d / (2 sqrt(cosT2)): cosT2 ~ 4e-6 at 1e-6 rad, 4e-12 at
    # 1e-12 rad, so 1e-12 and 1e-9
    ("critical - 1e-6 rad", incident(CRITICAL - 1e-6), Z, 1.5, 1e-12),
    ("critical - 1e-12 rad", incident(CRITICAL - 1e-12), Z, 1.5, 1e-9),
    ("critical + 1e-12 rad (TIR)", incident(CRITICAL + 1e-12), Z, 1.5, 0.0),
    ("critical + 1e-6 rad (TIR)", incident(CRITICAL + 1e-6), Z, 1.5, 0.0),
    ("TIR at 60 deg", incident(math.radians(60.0)), Z, 1.5, 0.0),
    ("TIR at grazing", grazing(0.0), Z, 1.5, 0.0),
    # eta = 1e-3: cosT2 = 1 - 1e-6 sin^2, well-conditioned
    ("eta 1e-3 at 45 deg", incident(math.radians(45.0)), Z, 1e-3, VECTOR_TOL),
    ("eta 1e-3 grazing", grazing(-1e-7), Z, 1e-3, VECTOR_TOL),
    # eta = 1e3: T = 1e3 I - (1e3 cosI - cosT) N is the difference of vectors of length
    # 1e3, so roundings scale by 1e3
    ("eta 1e3 head-on", incident(0.0), Z, 1e3, 1e3 * VECTOR_TOL),
    ("eta 1e3 at 1e-4 rad", incident(1e-4), Z, 1e3, 1e3 * VECTOR_TOL),
    ("eta 1e3 at 45 deg (TIR)", incident(math.radians(45.0)), Z, 1e3, 0.0),
    ("zero normal", normalize64([0.3, -0.4, -2.0]), np.zeros(3), 1 / 1.5, VECTOR_TOL),
    ("zero normal, eta > 1 (TIR)", normalize64([0.3, -0.4, -2.0]), np.zeros(3), 1.5, 0.0),
]


def reference_t(formula, i, n, eta):
    if formula == "cg":
        return refract_cg64(i, n, eta)
    if formula == "slide":
        return refract_slide64(i, n, eta)
    return refract_small64(i, n, 1.0 - eta)    # c = 1 - eta: the same bend to first order


def refraction_uniforms(formula, i, n, eta):
    ratio = {"smallAngleC": 1.0 - eta} if formula == "small_angle" else {"etaRatio": eta}
    return at_origin(i, n, transmittance=0.8, **ratio)


@pytest.mark.parametrize("formula", ["cg", "slide", "small_angle"])
@pytest.mark.parametrize("name, i, n, eta, tol", REFRACTION_CASES,
                         ids=[c[0] for c in REFRACTION_CASES])
def test_refraction(name, i, n, eta, tol, formula):
    program = refraction_program(formula)
    uniforms = refraction_uniforms(formula, i, n, eta)
    t = reference_t(formula, i, n, eta)
    if formula == "small_angle":
        tol = VECTOR_TOL * max(1.0, abs(1.0 - eta))    # normalize(i - c n): no TIR, no sqrt
    elif "TIR" in name:
        assert np.array_equal(t, np.zeros(3))        # the documented result: zero vector
    mesh = quad(0.0 if not np.any(n) else 1.0)
    rows_equal(vertex_varyings(program, mesh, uniforms)["T"], t, tol)
    image = draw(program, mesh, uniforms, {"decalMap": DECAL, "environmentMap": ENV})
    assert_image(image, DECAL_COLOR + 0.8 * (env(t) - DECAL_COLOR))


@pytest.mark.parametrize("formula", ["cg", "slide"])
@pytest.mark.parametrize("dot", [-1.0, -0.5, -1e-7, -1e-8, -1e-9, -1e-12, -1e-150])
def test_refraction_with_eta_one_is_the_incident_vector(dot, formula):
    """eta = 1: T = I exactly, down to grazing incidence. The literal cosT2 = 1 - (1 -
    cosI^2) loses cosI^2 below |I.N| ~ 1e-8 and returns 0 (TIR); softpipe's (1 - eta)
    (1 + eta) + (eta cosI)^2 is exact for eta = 1 until (I.N)^2 is subnormal (1.5e-154)."""
    i = grazing(dot)
    function = cg.refract if formula == "cg" else cg.refract_slide
    assert np.array_equal(function(tuple(i), tuple(Z), 1.0), i)
    literal = refract_cg64(i, Z, 1.0) if formula == "cg" else refract_slide64(i, Z, 1.0)
    if abs(dot) <= 1e-9:
        assert np.array_equal(literal, np.zeros(3))    # what the literal formula does
    if dot == -1e-8:
        assert np.abs(literal - i).max() > 1e-10       # 5% (cg) to 50% (slide) off in z


def test_refraction_with_eta_one_at_the_limits():
    """Exactly grazing (and (I.N)^2 underflowing to 0, |I.N| < 2.2e-162) is eta = 1's
    critical angle: cosT2 = 0, zero by Cg's (cosT2 > 0) mask; where (I.N)^2 is subnormal
    (|I.N| < 1.5e-154) T is I to within its precision; a back-facing normal makes Cg's
    formula reflect."""
    i = grazing(-1e-160)
    assert np.allclose(cg.refract(tuple(i), tuple(Z), 1.0), i, rtol=1e-3, atol=0.0)
    for dot in (0.0, -1e-170):
        i = grazing(dot)
        assert cg.refract(tuple(i), tuple(Z), 1.0) == (0.0, 0.0, 0.0)
        assert cg.refract_slide(tuple(i), tuple(Z), 1.0) == (0.0, 0.0, 0.0)
    i = normalize64([0.3, 0.1, 0.5])                      # I.N > 0: N on the wrong side
    t = np.array(cg.refract(tuple(i), tuple(Z), 1.0))
    assert np.allclose(t, reflect64(i, Z), atol=VECTOR_TOL)
    assert np.allclose(t, refract_cg64(i, Z, 1.0), atol=VECTOR_TOL)


@pytest.mark.parametrize("formula", ["cg", "slide"])
def test_refraction_at_the_critical_angle_itself(formula):
    """At the critical angle cosT2 is 0 in exact arithmetic and +-1e-16 in float: either
    the zero vector or a unit vector grazing the surface, never NaN, across a sweep of
    +-1e-9 rad around it (|T.N| = sqrt(cosT2) < 1e-4 there)."""
    function = cg.refract if formula == "cg" else cg.refract_slide
    for theta in np.linspace(CRITICAL - 1e-9, CRITICAL + 1e-9, 41):
        t = np.array(function(tuple(incident(theta)), tuple(Z), 1.5))
        assert np.all(np.isfinite(t))
        if np.any(t):
            assert abs(np.linalg.norm(t) - 1.0) < 1e-12 and abs(t[2]) < 1e-4
        else:
            assert theta >= CRITICAL - 1e-15


def test_the_slides_sqrt_of_a_negative_number():
    """Under TIR the slide's k = sqrt(1 + (w - r)(w + r)) is NaN in naive float code;
    softpipe returns the zero vector (as Cg), and no NaN reaches the image (above)."""
    i = incident(math.radians(60.0))
    assert np.all(np.isnan(refract_slide64(i, Z, 1.5, guarded=False)))
    assert cg.refract_slide(tuple(i), tuple(Z), 1.5) == (0.0, 0.0, 0.0)


# -- Fresnel and dispersion --------------------------------------------------------------

ETAS = np.array([1 / 1.51, 1 / 1.52, 1 / 1.53])
ONES = np.ones(3)
FRESNEL_CASES = [   # (id, I (not normalized), N direction, fresnelPower)
    # normalize(-(1,1,1)) . normalize(1,1,1) = -1 - 2.2e-16: 1 + I.N rounds below 0
    ("1+I.N<0, power 0.5", -ONES, ONES, 0.5),
    ("1+I.N<0, power 0", -ONES, ONES, 0.0),
    ("1+I.N<0, power 50", -ONES, ONES, 50.0),
    ("grazing I.N=-1e-7, power 50", 2.0 * grazing(-1e-7), Z, 50.0),
    ("grazing I.N=-1e-7, power 0", 2.0 * grazing(-1e-7), Z, 0.0),
    ("back-facing, power 50", np.array([0.3, 0.0, 0.5]), Z, 50.0),
    ("zero normal, power 5", np.array([0.3, -0.4, -2.0]), np.zeros(3), 5.0),
]
BIAS, SCALE = 0.1, 0.9


def dispersion_reference(i_raw, n, power, fresnel):
    """C7E5v's vectors and factor, then C7E6f's colour, in float64."""
    r = reflect64(i_raw, n)
    i = normalize64(i_raw)
    ts = [refract_cg64(i, n, eta) for eta in ETAS]
    if fresnel == "exact":
        factor = fresnel_exact64(i, n, ETAS[1])
    else:
        factor = fresnel_empirical64(i, n, BIAS, SCALE, power, clamp=fresnel == "clamped")
    refracted = np.array([env(ts[0])[0], env(ts[1])[1], env(ts[2])[2], 1.0])
    return r, ts, factor, refracted + factor * (env(r) - refracted)


@pytest.mark.parametrize("fresnel", ["empirical", "clamped", "exact", "per-fragment"])
@pytest.mark.parametrize("name, i, n, power", FRESNEL_CASES, ids=[c[0] for c in FRESNEL_CASES])
def test_dispersion(name, i, n, power, fresnel):
    per_fragment = fresnel == "per-fragment"
    kind = "empirical" if per_fragment else fresnel
    program = dispersion_program(kind, per_fragment=per_fragment)
    normal = normalize64(n)
    r, ts, factor, color = dispersion_reference(i, normal, power, kind)
    uniforms = at_origin(i, n, etaRatio=ETAS, fresnelBias=BIAS, fresnelScale=SCALE,
                         fresnelPower=power)
    mesh = quad(1.0 if np.any(n) else 0.0)
    varyings = vertex_varyings(program, mesh, uniforms)
    if not per_fragment:
        # pow amplifies the base's relative rounding by the power: 50 * 1e-16, and the
        # back-facing base 1.5^50 = 6e8 makes the unclamped factor large: relative tolerance
        rows_equal(varyings["reflectionFactor"], factor, VECTOR_TOL * max(1.0, abs(factor)))
        rows_equal(varyings["R"], r, 3 * VECTOR_TOL)
        for name_t, t in zip(("TRed", "TGreen", "TBlue"), ts, strict=True):
            rows_equal(varyings[name_t], t, VECTOR_TOL)
    image = draw(program, mesh, uniforms, {"environmentMap": ENV})
    # the factor extrapolates the lerp (unclamped empirical, back-facing): colours scale
    assert_image(image, color, IMAGE_TOL * max(1.0, abs(factor)))


@pytest.mark.parametrize("power", [0.0, 0.5, 5.0, 50.0])
def test_fresnel_base_below_zero_is_zero_not_nan(power):
    """Naive pow(1 + I.N, p) of a base of -2.2e-16 is NaN for fractional p; softpipe
    takes the base as 0: the factor is bias (0^p, p > 0) or bias + scale (0^0 = 1)."""
    n = normalize64(ONES)
    i = -n
    assert 1.0 + np.dot(i, n) < 0.0
    naive = fresnel_empirical64(i, n, BIAS, SCALE, power, guarded=False)
    assert math.isnan(naive) if power == 0.5 else math.isfinite(naive)
    expected = BIAS + SCALE if power == 0.0 else BIAS
    for clamp in (False, True):
        assert cg.fresnel_empirical(tuple(i), tuple(n), BIAS, SCALE, power, clamp) == expected


def test_fresnel_exact_with_eta_one_reflects_nothing():
    """eta = 1 is no interface: R = 0 at every angle but exactly grazing (the limit 1 of
    every other eta there). The literal cosT2 rounds to 0 at I.N = -1e-9 and says 1."""
    for dot in (-1.0, -0.3, -1e-7, -1e-9, -1e-12):
        assert cg.fresnel_exact(tuple(grazing(dot)), tuple(Z), 1.0) == 0.0
    assert fresnel_exact64(grazing(-1e-9), Z, 1.0) == 1.0
    assert cg.fresnel_exact(tuple(grazing(0.0)), tuple(Z), 1.0) == 1.0


# -- lat-long and sphere maps: poles, seam, the arccos clamp, the singular point ---------

# R is set exactly through I = (r_x, r_y, -r_z) and N = +z: reflect gives (r_x, r_y, r_z)
LATLONG_CASES = [
    ("+Z pole", [0.0, 0.0, 1.0]),
    ("-Z pole", [0.0, 0.0, -1.0]),
    ("1e-7 from +Z pole along x", [1e-7, 0.0, 1.0]),
    ("1e-7 from +Z pole along y", [0.0, 1e-7, 1.0]),
    ("arccos(1 + 1e-7), -Z", [0.0, 0.0, -(1.0 + 1e-7)]),
    ("arccos(1 + 1e-7), +Z", [0.0, 0.0, 1.0 + 1e-7]),
    ("seam", [1.0, 0.0, 0.0]),
    ("seam - 1e-12", [1.0, -1e-12, 0.0]),
    ("seam + 1e-12", [1.0, 1e-12, 0.0]),
    ("seam - 1e-300", [1.0, -1e-300, 0.3]),
    ("r_x = 0", [0.0, -1.0, 0.2]),
]


def through_plus_z(r):
    r = np.asarray(r, dtype=np.float64)
    return np.array([r[0], r[1], -r[2]]), Z


def test_naive_lat_long_and_sphere_map_formulas_fail_here():
    """What the slides' formulas do in naive float code at these inputs."""
    with np.errstate(invalid="ignore", divide="ignore"):
        assert math.isnan(np.arccos(np.float64(1.0 + 1e-7)))          # rho of -r_z > 1
        x, y, z = np.float64(0.0), np.float64(0.0), np.float64(-1.0)
        m = 2.0 * np.sqrt(x * x + y * y + (z + 1.0) ** 2)
        assert math.isnan(x / m) and m == 0.0                          # sphere map, m = 0
    assert latlong_coords(0.0, 0.0, -(1.0 + 1e-7)) == (0.0, 0.0)
    assert sphere_map_coords(0.0, 0.0, -1.0) == (1.0, 0.5)


@pytest.mark.parametrize("name, r", LATLONG_CASES, ids=[c[0] for c in LATLONG_CASES])
def test_lat_long(name, r):
    """Per-fragment (u, v) of the interpolated R: (u, v) against the float64 formula within
    1e-12 (the normalization and atan2 round at ~1e-16; at the seam u = 1 - 1.6e-13 and
    u = 0 are the same place of a REPEAT texture, compared modulo 1); then the image."""
    r = np.asarray(r, dtype=np.float64)
    u, v = latlong64(r)
    su, sv = latlong_coords(*r)
    assert abs((su - u + 0.5) % 1.0 - 0.5) <= 1e-12 and abs(sv - v) <= 1e-12
    i, n = through_plus_z(r)
    program = reflection_program("latlong")
    uniforms = at_origin(i, n, reflectivity=1.0)
    rows_equal(vertex_varyings(program, quad(), uniforms)["R"], r, 0.0)
    image = draw(program, quad(), uniforms, {"decalMap": DECAL, "environmentMap": LATLONG})
    texel = LATLONG.sample(np.array([[u, v]]))[0]
    assert_image(image, DECAL_COLOR + (texel - DECAL_COLOR))


def test_lat_long_is_continuous_across_the_seam_and_not_at_the_poles():
    """Across the seam (REPEAT in u) the colour is continuous; 1e-7 from a pole it
    depends on the azimuth (the map converges there, slide 1a): the formula's nature."""
    colour = lambda r: LATLONG.sample(np.array([latlong64(np.array(r))]))[0]  # noqa: E731
    assert np.abs(colour([1.0, -1e-12, 0.0]) - colour([1.0, 1e-12, 0.0])).max() < 1e-9
    assert np.abs(colour([1e-7, 0.0, 1.0]) - colour([0.0, 1e-7, 1.0])).max() > 1e-3


SPHERE_CASES = [
    ("r = (0, 0, -1)", [0.0, 0.0, -1.0]),
    ("1e-7 from (0, 0, -1), +x", [1e-7, 0.0, -1.0]),
    ("1e-7 from (0, 0, -1), +y", [0.0, 1e-7, -1.0]),
    ("1e-7 from (0, 0, -1), -x-y", [-1e-7 / math.sqrt(2), -1e-7 / math.sqrt(2), -1.0]),
    ("r = (0, 0, 1), the centre", [0.0, 0.0, 1.0]),
    ("r = 0 (eye on the surface)", [0.0, 0.0, 0.0]),
]


@pytest.mark.parametrize("name, r", SPHERE_CASES, ids=[c[0] for c in SPHERE_CASES])
def test_sphere_map(name, r):
    """(s, t) against the float64 formula within 1e-12: 1e-7 from the singular point m is
    ~2e-7, m^2 = r_x^2 + r_y^2 + (z + 1)^2 and the rounding of z + 1 (1e-16) enters
    squared, so only relative roundings remain (measured 4e-16); there (s, t) lies on the
    rim at the direction's azimuth, at r = (0, 0, -1) it is (1, 1/2)."""
    r = np.asarray(r, dtype=np.float64)
    s, t = sphere64(r)
    assert np.allclose(sphere_map_coords(*r), (s, t), rtol=0.0, atol=1e-12)
    i, n = through_plus_z(r)
    program = reflection_program("spheremap")
    uniforms = at_origin(i, n, reflectivity=1.0, sphereMapBasis=np.eye(3))
    image = draw(program, quad(), uniforms, {"decalMap": DECAL, "environmentMap": SPHERE})
    texel = SPHERE.sample(np.array([[s, t]]))[0]
    assert_image(image, DECAL_COLOR + (texel - DECAL_COLOR))


# -- bump mapping: flat and steep height fields, the zero normal --------------------------

LIGHT = np.array([0.3, -0.2, 1.5])


def bump_reference(normal_map, normalize):
    """C8E2f per pixel centre of the wall filling the viewport: uv = (x + 1/2) / 32,
    L = light - position, d = expand(normal map at uv) . normalize(L) (exactly, or by the
    normalization cube map)."""
    c = (np.arange(SIZE) + 0.5) / SIZE
    s, t = np.meshgrid(c, c[::-1])                       # top row first
    uv = np.stack([s.ravel(), t.ravel()], axis=1)
    light = LIGHT - np.stack([2 * uv[:, 0] - 1, 2 * uv[:, 1] - 1, np.zeros(len(uv))], axis=1)
    normals = (normal_map.sample(uv)[:, :3] - 0.5) * 2.0
    if normalize == "exact":
        unit = light / np.linalg.norm(light, axis=1, keepdims=True)
    else:
        unit = (NORMALIZE_CUBE.sample(light)[:, :3] - 0.5) * 2.0
    d = np.sum(normals * unit, axis=1)
    return np.repeat(d[:, None], 4, axis=1).reshape(SIZE, SIZE, 4)


def bump_textures(normal_map, normalize):
    return ({"normalMap": normal_map, "normalizeCube": NORMALIZE_CUBE} if normalize == "cube"
            else {"normalMap": normal_map})


def test_flat_height_field_decodes_to_the_geometric_normal_exactly():
    """A flat height field's map holds (0.5, 0.5, 1) and decodes, filtered anywhere at any
    level of detail, to (0, 0, 1) exactly (the bilinear blend is exact for equal
    texels); the map of (0.5, 0.5, 0.5) texels decodes to the zero vector exactly."""
    rng = np.random.default_rng(7)
    uv = rng.uniform(-3.0, 3.0, size=(2000, 2))
    lod = rng.uniform(-1.0, 4.0, size=2000)
    flat = normal_map_from_height(np.zeros((8, 8)), min_filter=sp.LINEAR_MIPMAP_LINEAR)
    assert np.array_equal(np.unique(flat.levels[0].reshape(-1, 4), axis=0), [[0.5, 0.5, 1, 1]])
    assert np.array_equal((flat.sample(uv, lod)[:, :3] - 0.5) * 2.0, np.tile(Z, (len(uv), 1)))
    half = Texture2D(np.full((4, 4, 3), 0.5))
    assert np.array_equal((half.sample(uv)[:, :3] - 0.5) * 2.0, np.zeros((len(uv), 3)))


@pytest.mark.parametrize("step", [1e4, 1e200, 1e308])
def test_steep_height_field_normals(step):
    """Steps of 1e4 (and up to float64's limit, where the difference of +-1e308
    overflows to inf): the normal map against normalize(-d_u, -d_v, 1) in float64; the
    stored texels are float32, so within half an ulp of 1 (6e-8). Naive normalization
    (sqrt of the sum of squares) overflows to inf from slopes of 1.4e154."""
    height = np.zeros((8, 8))
    height[:, 4:] = step
    if step == 1e308:
        height[:, :4] = -step                             # differences of 2e308 overflow
    with np.errstate(over="ignore"):
        d_u = np.roll(height, -1, axis=1) - height
        d_v = np.roll(height, -1, axis=0) - height
    d_u = np.clip(d_u, -np.finfo(float).max, np.finfo(float).max)   # the vertical limit
    n = np.stack([-d_u, -d_v, np.ones_like(d_u)], axis=-1)
    n /= np.max(np.abs(n), axis=-1, keepdims=True)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    texels = normal_map_from_height(height).levels[0]
    assert np.all(np.isfinite(texels))
    assert np.abs(texels[..., :3] - (n + 1.0) / 2.0).max() <= 6e-8
    # at the step the normal lies almost in the tangent plane, pointing down the slope
    assert texels[0, 3, 0] < 1e-8 and texels[0, 3, 2] == pytest.approx(0.5 + 0.5 / step)


@pytest.mark.parametrize("normalize", ["cube", "exact"])
@pytest.mark.parametrize("field", ["flat", "steps 1e4", "texel (0.5, 0.5, 0.5)"])
def test_bump(field, normalize):
    """Each pixel against the float64 C8E2f of its centre (same sampler calls, so
    IMAGE_TOL); the flat field's d is the light's z exactly as the geometric normal
    gives it (exact variant: within IMAGE_TOL of L_z / |L|); the zero normal gives 0."""
    if field == "flat":
        normal_map = normal_map_from_height(np.zeros((8, 8)))
    elif field == "steps 1e4":
        height = np.zeros((8, 8))
        height[:, 4:] = 1e4
        normal_map = normal_map_from_height(height)
    else:
        normal_map = Texture2D(np.full((4, 4, 3), 0.5))
    program = bump_program(normalize)
    image = draw(program, wall(1.0), {"lightPosition": LIGHT},
                 bump_textures(normal_map, normalize))
    expected = bump_reference(normal_map, normalize)
    assert_image(image, expected)
    if field == "texel (0.5, 0.5, 0.5)":
        assert np.array_equal(image, np.zeros_like(image))
    if field == "flat" and normalize == "exact":
        c = (np.arange(SIZE) + 0.5) / SIZE * 2.0 - 1.0
        x, y = np.meshgrid(c, c[::-1])
        light = np.stack([LIGHT[0] - x, LIGHT[1] - y, np.full_like(x, LIGHT[2])], axis=-1)
        assert_image(image[..., 0], light[..., 2] / np.linalg.norm(light, axis=-1))


def test_light_at_the_surface_point():
    """L = 0: the exact variant's normalize gives 0 (d = 0); the cube variant looks up the
    zero vector, +Z's centre, and decodes it to about +z (d = n_z, to a texel's angle)."""
    assert cg.normalize((0.0, 0.0, 0.0)) == (0.0, 0.0, 0.0)
    light = np.array(cube_normalized(NORMALIZE_CUBE.sampler(), (0.0, 0.0, 0.0)))
    assert np.allclose(light, (NORMALIZE_CUBE.sample([[0.0, 0.0, 1.0]])[0, :3] - 0.5) * 2.0)
    assert np.allclose(light, Z, atol=0.03)


def test_zero_normal_in_the_specular_variant_is_ambient_only():
    """diffuse_specular with the zero normal: n.l = 0, so no diffuse and (Mesa's rule) no
    specular, whatever the shininess: diffuseColor * ambient, finite."""
    light, half = tuple(normalize64([0.3, 0.2, 1.0])), tuple(normalize64([0.0, 0.1, 1.0]))
    color = np.array([0.8, 0.6, 0.4])
    for shininess in (0.0, 1.0, 128.0):
        out = diffuse_specular((0.0, 0.0, 0.0), light, half, 0.1, color, ONES, shininess)
        assert np.array_equal(out, [*(0.1 * color), 1.0])


# -- large scenes: coordinates of 1e6 -----------------------------------------------------

CENTER = np.array([1e6, 1e6, 1e6])
VIEW = np.array([2.0, 3.0, 6.0]) / 7.0


def large_scene(distance, dtype):
    """R = reflect(P - E, N) for a radius-0.9 sphere moved to 1e6 by modelToWorld and an eye
    ``distance`` away, the positions transformed and everything computed in ``dtype``."""
    mesh = uv_sphere(0.9, 8, 16)
    model_to_world = np.eye(4)
    model_to_world[:3, 3] = CENTER
    p = np.concatenate([mesh.positions, np.ones((len(mesh.positions), 1))], axis=1)
    world = (p.astype(dtype) @ model_to_world.astype(dtype).T)[:, :3]
    i = world - (CENTER + distance * VIEW).astype(dtype)
    n = mesh.normals.astype(dtype)
    r = i - dtype(2.0) * np.sum(n * i, axis=1, keepdims=True) * n
    return mesh, model_to_world, r.astype(np.float64)


def angle(a, b):
    """Angles between rows, as atan2(|a x b|, a . b) (arccos near 1 resolves only 1.5e-8)."""
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.sum(a * b, axis=1))


@pytest.mark.parametrize("distance, float32_bound", [(1e6, 1e-6), (10.0, 2e-2)])
def test_large_coordinates_float32_versus_float64(distance, float32_bound):
    """float32 rounds positions near 1e6 to its spacing there (0.0625): with the eye 1e6
    away the reflection vectors are off by up to 2.3e-7 rad (measured; median 7.6e-8);
    with the eye 10 away I = P - E cancels and they are off by up to 7.6e-3 rad (0.43
    deg). softpipe computes in float64: its per-vertex R matches the float64 NumPy R to
    6e-16 rad (measured); the tolerance 1e-12 is the rounding of 1e6-sized numbers
    (1e-10) over |I| >= 10, with margin."""
    mesh, model_to_world, r64 = large_scene(distance, np.float64)
    _, _, r32 = large_scene(distance, np.float32)
    error32 = angle(r32, r64).max()
    print(f"eye {distance:g} away: float32 R off by {error32:.3g} rad")
    assert 1e-8 < error32 < float32_bound
    if distance == 10.0:
        assert error32 > 1e-3                                # the cancellation is real
    program = reflection_program()
    uniforms = {"modelToWorld": model_to_world, "eyePositionW": CENTER + distance * VIEW,
                "reflectivity": 1.0}
    r_softpipe = vertex_varyings(program, mesh, uniforms)["R"]
    assert angle(r_softpipe, r64).max() < 1e-12


def test_large_coordinates_draw_as_at_the_origin():
    """The sphere at 1e6 with the eye 1e6 away draws (within IMAGE_TOL, finite) what the
    same sphere at the origin with the eye at the same offset draws: float64 keeps it."""
    mesh, far, _ = large_scene(1e6, np.float64)
    images = []
    for center in (CENTER, np.zeros(3)):
        model_to_world = far.copy()
        model_to_world[:3, 3] = center
        uniforms = {"modelToWorld": model_to_world, "eyePositionW": center + 1e6 * VIEW,
                    "reflectivity": 1.0}
        images.append(draw(reflection_program(), mesh, uniforms,
                           {"decalMap": DECAL, "environmentMap": ENV}))
    assert np.mean(images[1][..., 3] > 0) > 0.5                 # the sphere is there
    assert_image(images[0], images[1])


# -- bad uniforms: a clear error naming the uniform, before anything is drawn ------------

GOOD = {
    "reflection": (dict(reflectivity=0.5), {"decalMap": DECAL, "environmentMap": ENV}),
    "refraction": (dict(etaRatio=0.7, transmittance=0.8),
                   {"decalMap": DECAL, "environmentMap": ENV}),
    "dispersion": (dict(etaRatio=ETAS, fresnelBias=0.1, fresnelScale=0.9, fresnelPower=5.0),
                   {"environmentMap": ENV}),
    "bump": (dict(lightPosition=LIGHT),
             {"normalMap": Texture2D(np.full((2, 2, 3), 0.5)), "normalizeCube": ENV}),
}
FACTORIES = {"reflection": reflection_program, "refraction": refraction_program,
             "dispersion": dispersion_program, "bump": bump_program}
MISSING = object()
BAD_UNIFORMS = [   # (factory, factory kwargs, uniform, bad value)
    ("reflection", {}, "reflectivity", float("nan")),
    ("reflection", {}, "reflectivity", MISSING),
    ("reflection", {}, "reflectivity", np.array([0.5, 0.5])),
    ("reflection", {}, "modelToWorld", np.eye(3)),
    ("reflection", {}, "modelToWorld", MISSING),
    ("reflection", {}, "eyePositionW", [0.0, 0.0, float("nan")]),
    ("reflection", {}, "eyePositionW", [0.0, 0.0, 1.0, 1.0]),
    ("reflection", {"environment": "spheremap"}, "sphereMapBasis", MISSING),
    ("reflection", {"environment": "spheremap"}, "sphereMapBasis", np.eye(4)),
    ("reflection", {"per_fragment": True}, "eyePositionW", "eye"),
    ("refraction", {}, "etaRatio", 0.0),
    ("refraction", {}, "etaRatio", -1.0),
    ("refraction", {}, "etaRatio", float("nan")),
    ("refraction", {}, "etaRatio", float("inf")),
    ("refraction", {}, "etaRatio", [0.7, 0.7]),
    ("refraction", {}, "etaRatio", MISSING),
    ("refraction", {"formula": "slide"}, "etaRatio", 0.0),
    ("refraction", {"formula": "small_angle"}, "smallAngleC", MISSING),
    ("refraction", {"formula": "small_angle"}, "smallAngleC", float("nan")),
    ("refraction", {}, "transmittance", float("nan")),
    ("refraction", {}, "modelToWorld", np.full((4, 4), np.nan)),
    ("dispersion", {}, "etaRatio", [0.7, 0.0, 0.7]),
    ("dispersion", {}, "etaRatio", [0.7, -0.7, 0.7]),
    ("dispersion", {}, "etaRatio", [0.7, float("nan"), 0.7]),
    ("dispersion", {}, "etaRatio", [0.7, 0.7]),
    ("dispersion", {}, "etaRatio", 0.7),
    ("dispersion", {"fresnel": "exact"}, "etaRatio", MISSING),
    ("dispersion", {}, "fresnelPower", -1.0),
    ("dispersion", {}, "fresnelPower", float("nan")),
    ("dispersion", {}, "fresnelBias", MISSING),
    ("dispersion", {"per_fragment": True}, "fresnelScale", float("inf")),
    ("dispersion", {"fresnel": "clamped"}, "eyePositionW", MISSING),
    ("bump", {}, "lightPosition", MISSING),
    ("bump", {}, "lightPosition", [0.0, 0.0, 1.0, 1.0]),
    ("bump", {"normalize": "exact"}, "lightPosition", [float("nan"), 0.0, 1.0]),
    ("bump", {"specular": True}, "shininess", -1.0),
    ("bump", {"specular": True}, "diffuseColor", [1.0, 1.0]),
    ("bump", {"specular": True}, "eyePosition", MISSING),
]
SPECULAR = dict(ambient=0.1, diffuseColor=[1.0, 1.0, 1.0], specularColor=[1.0, 1.0, 1.0],
                shininess=8.0, eyePosition=[0.0, 0.0, 3.0])


def assert_refused(factory, kwargs, uniforms, textures, name):
    """The draw raises an error naming ``name`` and the framebuffer is as cleared."""
    ctx = sp.Context(8, 8, hdr=True)
    ctx.clear_color(0.2, 0.4, 0.6, 0.8)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    before = ctx.read_pixels_float()
    with pytest.raises((ValueError, TypeError), match=repr(name)):
        ctx.draw(quad(), program=FACTORIES[factory](**kwargs), uniforms=uniforms,
                 textures=textures)
    assert np.array_equal(ctx.read_pixels_float(), before)


def good_uniforms(factory, kwargs):
    uniforms, textures = GOOD[factory]
    uniforms = dict(uniforms)
    if factory != "bump":
        uniforms.update(at_origin([0.0, 0.0, -2.0], Z))
    if kwargs.get("environment") == "spheremap":
        uniforms["sphereMapBasis"] = np.eye(3)
    if kwargs.get("formula") == "small_angle":
        uniforms["smallAngleC"] = 0.3
    if kwargs.get("specular"):
        uniforms.update(SPECULAR)
    return uniforms, dict(textures)


@pytest.mark.parametrize("factory, kwargs, name, value", BAD_UNIFORMS,
                         ids=[f"{f}-{n}={'missing' if v is MISSING else v!r}-{k}"
                              for f, k, n, v in BAD_UNIFORMS])
def test_bad_uniform_is_refused_before_drawing(factory, kwargs, name, value):
    uniforms, textures = good_uniforms(factory, kwargs)
    if value is MISSING:
        del uniforms[name]
    else:
        uniforms[name] = value
    assert_refused(factory, kwargs, uniforms, textures, name)


MISSING_TEXTURES = [
    ("reflection", {}, "environmentMap"),
    ("reflection", {}, "decalMap"),
    ("reflection", {"environment": "latlong", "per_fragment": True}, "environmentMap"),
    ("refraction", {"formula": "slide"}, "environmentMap"),
    ("dispersion", {"per_fragment": True}, "environmentMap"),
    ("bump", {}, "normalizeCube"),
    ("bump", {"normalize": "exact", "specular": True}, "normalMap"),
]


@pytest.mark.parametrize("factory, kwargs, name", MISSING_TEXTURES,
                         ids=[f"{f}-{n}-{k}" for f, k, n in MISSING_TEXTURES])
def test_missing_texture_is_refused_before_drawing(factory, kwargs, name):
    uniforms, textures = good_uniforms(factory, kwargs)
    del textures[name]
    assert_refused(factory, kwargs, uniforms, textures, name)
    textures[name] = np.zeros((4, 4, 4))                   # an array is not a texture
    assert_refused(factory, kwargs, uniforms, textures, name)
