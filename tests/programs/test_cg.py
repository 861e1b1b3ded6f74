"""Cg's library functions against Snell's law, the Fresnel equations and float64 NumPy
evaluations of the slides' formulas, in the stiff cases the lecture warns about."""

import math

import numpy as np
import pytest
from numba import njit

from softpipe import cg


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def incident(theta: float):
    """A unit incident direction at angle theta to the normal (0, 0, 1), coming down."""
    return (math.sin(theta), 0.0, -math.cos(theta))


N = (0.0, 0.0, 1.0)


def test_reflect_matches_the_slide_formula():
    rng = np.random.default_rng(0)
    for _ in range(50):
        i, n = rng.normal(size=3), unit(rng.normal(size=3))
        assert np.allclose(cg.reflect(tuple(i), tuple(n)), i - 2 * np.dot(n, i) * n, atol=1e-14)


@pytest.mark.parametrize("eta", [1 / 1.33, 1 / 1.5, 0.9, 1.2, 1.5])
@pytest.mark.parametrize("theta_degrees", [0.0, 10.0, 45.0, 80.0, 89.999])
def test_refract_obeys_snells_law(eta, theta_degrees):
    theta = math.radians(theta_degrees)
    t = np.array(cg.refract(incident(theta), N, eta))
    sin_t = eta * math.sin(theta)
    if sin_t >= 1.0:
        assert np.array_equal(t, np.zeros(3))              # total internal reflection
        return
    assert np.isclose(np.linalg.norm(t), 1.0, atol=1e-12)
    assert np.isclose(math.hypot(t[0], t[1]), sin_t, atol=1e-12)   # n1 sin1 = n2 sin2
    assert t[2] < 0 and abs(t[1]) < 1e-15                   # onward, in the plane of incidence


def test_refract_with_eta_one_returns_the_incident_direction():
    rng = np.random.default_rng(1)
    for _ in range(50):
        n = unit(rng.normal(size=3))
        i = unit(rng.normal(size=3))
        i = i if np.dot(i, n) < 0 else -i
        assert np.allclose(cg.refract(tuple(i), tuple(n), 1.0), i, atol=1e-15)


def test_refract_around_the_critical_angle():
    eta = 1.5                                               # glass to air
    critical = math.asin(1 / eta)
    below = np.array(cg.refract(incident(critical - 1e-9), N, eta))
    assert np.isclose(np.linalg.norm(below), 1.0) and abs(below[2]) < 1e-3   # grazing out
    assert cg.refract(incident(critical + 1e-9), N, eta) == (0.0, 0.0, 0.0)
    # no NaN anywhere in a sweep across it
    angles = np.linspace(critical - 1e-6, critical + 1e-6, 201)
    sweep = [cg.refract(incident(a), N, eta) for a in angles]
    assert np.all(np.isfinite(sweep))


@pytest.mark.parametrize("eta", [1e-3, 1e3])
def test_refract_with_extreme_ratios_is_finite(eta):
    for theta in np.linspace(0, math.pi / 2, 50):
        t = np.array(cg.refract(incident(theta), N, eta))
        assert np.all(np.isfinite(t))
        assert np.linalg.norm(t) == 0.0 or np.isclose(np.linalg.norm(t), 1.0)


def test_the_slides_refraction_formula_is_cgs_refract():
    rng = np.random.default_rng(2)
    for _ in range(200):
        i, n = tuple(unit(rng.normal(size=3))), tuple(unit(rng.normal(size=3)))
        eta = float(rng.uniform(0.3, 2.0))
        assert np.allclose(cg.refract_slide(i, n, eta), cg.refract(i, n, eta), atol=1e-12)


def test_small_angle_refraction_is_close_only_at_small_angles():
    eta = 1 / 1.33
    c = 1 - eta                                # matches the exact bend to first order
    small = np.array(cg.refract_small_angle(incident(math.radians(5)), N, c))
    exact = np.array(cg.refract(incident(math.radians(5)), N, eta))
    assert np.degrees(math.acos(np.clip(small @ exact, -1, 1))) < 0.5
    large = np.array(cg.refract_small_angle(incident(math.radians(70)), N, c))
    exact = np.array(cg.refract(incident(math.radians(70)), N, eta))
    assert np.degrees(math.acos(np.clip(large @ exact, -1, 1))) > 2.0


@pytest.mark.parametrize("length", [0.0, 1e-300, 1e-20, 1.0, 1e20, 1e300, math.inf])
def test_normalize_is_finite_for_any_length(length):
    v = tuple(np.array([3.0, -4.0, 12.0]) / 13.0 * length)
    result = np.array(cg.normalize(v))
    assert np.all(np.isfinite(result))
    if length == 0.0:
        assert np.array_equal(result, np.zeros(3))
    elif math.isinf(length):
        assert np.allclose(result, unit([1, -1, 1]))
    else:
        assert np.allclose(result, [3 / 13, -4 / 13, 12 / 13], atol=1e-15)


def test_fresnel_empirical_at_grazing_incidence_has_no_nan():
    # 1 + I.N rounds below zero for a normal slightly longer than 1
    i, n = (0.0, 0.0, -1.0), (0.0, 0.0, 1.0 + 1e-15)
    assert 1.0 + cg.dot(i, n) < 0.0
    for power in (0.0, 0.5, 5.0, 50.0):
        for clamp in (True, False):
            value = cg.fresnel_empirical(i, n, 0.1, 0.9, power, clamp)
            assert math.isfinite(value)
    assert cg.fresnel_empirical(i, n, 0.1, 0.9, 0.0, False) == pytest.approx(1.0)  # 0^0 = 1
    assert cg.fresnel_empirical(incident(math.radians(89.99)), N, 0.1, 0.9, 50.0, True) <= 1.0


def test_fresnel_exact_known_values():
    eta = 1 / 1.5                                           # air to glass
    assert cg.fresnel_exact(incident(0.0), N, eta) == pytest.approx(0.04)
    assert cg.fresnel_exact(incident(math.radians(89.9999)), N, eta) == pytest.approx(1.0, abs=1e-4)
    brewster = math.atan(1.5)                               # R_p = 0 there
    rs = ((math.cos(brewster) - 1.5 * math.cos(math.asin(math.sin(brewster) / 1.5)))
          / (math.cos(brewster) + 1.5 * math.cos(math.asin(math.sin(brewster) / 1.5)))) ** 2
    assert cg.fresnel_exact(incident(brewster), N, eta) == pytest.approx(rs / 2, rel=1e-9)
    assert cg.fresnel_exact(incident(math.radians(60)), N, 1.5) == 1.0   # TIR inside glass


def test_per_vertex_runs_the_same_code_as_a_fragment_would():
    rng = np.random.default_rng(4)
    i = np.array([unit(v) for v in rng.normal(size=(20, 3))])
    n = np.array([unit(v) for v in rng.normal(size=(20, 3))])
    t = cg.per_vertex(cg.refract, i, n, 0.7)
    r = cg.per_vertex(cg.reflect, i, n)
    for k in range(20):
        assert np.array_equal(t[k], cg.refract(tuple(i[k]), tuple(n[k]), 0.7))
        assert np.array_equal(r[k], cg.reflect(tuple(i[k]), tuple(n[k])))


@njit
def flipped(v):
    return (-v[0], -v[1], -v[2])


def test_per_vertex_takes_every_lecture_formula_and_any_other_function():
    """The lecture's functions run through their cached kernels, a user's function
    through the generic loop; both give what one call per row gives."""
    rng = np.random.default_rng(5)
    i = np.array([unit(v) for v in rng.normal(size=(8, 3))])
    n = np.array([unit(v) for v in rng.normal(size=(8, 3))])
    for function, args in ((cg.normalize, (i * 3.0,)), (cg.refract_slide, (i, n, 0.8)),
                           (cg.refract_small_angle, (i, n, 0.5)), (flipped, (i,))):
        rows = cg.per_vertex(function, *args)
        for k in range(8):
            row_args = [tuple(a[k]) for a in args if isinstance(a, np.ndarray)]
            expected = function(*row_args, *[a for a in args if not isinstance(a, np.ndarray)])
            assert np.array_equal(rows[k], expected), function
