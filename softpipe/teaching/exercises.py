"""Checkers for the course's exercises: each takes the student's answer, returns None
when it is right and raises :class:`WrongAnswer` saying what is wrong (which input, what
the formula gives, what the answer gave, and the likely slip) when it is not.

Every checker compares against softpipe's own implementation and states the formula:

- :func:`check_cube_face`: GL 4.6 table 8.19 (cube map face selection);
- :func:`check_latlong_uv`: the lat-long map's (u, v), the lecture's section 1a;
- :func:`check_reflection_matrix`: the planar mirror M = [[I - 2 n n^T, 2 (n . p) n],
  [0, 1]] (Sík tükröződés);
- :func:`check_shadow_matrix`: the projected shadow on y = 0 from similar triangles
  (Vetített árnyék);
- :func:`check_bump_offsets`: bump mapping variant 1, n' = normalize(n + b_u u + b_v v).

The answer's own type or shape being wrong is a wrong answer too; the checker's other
arguments (a plane, a light) are validated with TypeError/ValueError naming them.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..lecture.shadow import shadow_matrix
from ..textures.latlong import latlong_coords
from ..textures.normal_maps import normal_map_from_offsets
from ..textures.sampling import cube_face
from ..transforms import planar_reflection
from ..validation import finite_vector, real_array

TOLERANCE = 1e-6
"""Absolute tolerance of every comparison (float32 answers pass)."""

FACE_NAMES = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")

# Table 8.19: per face, the major axis and the formulas of sc and tc.
_FACE_TABLE = (("x", "-r_z", "-r_y"), ("x", "r_z", "-r_y"), ("y", "r_x", "r_z"),
               ("y", "r_x", "-r_z"), ("z", "r_x", "-r_y"), ("z", "-r_x", "-r_y"))

CUBE_DIRECTIONS = (
    (1.0, 0.2, -0.3), (-1.0, 0.3, 0.4), (0.2, 1.0, 0.3), (0.2, -0.9, 0.3),
    (-0.4, 0.1, 1.0), (0.3, -0.2, -1.0), (2.0, -6.0, 1.5), (0.0, 0.0, -5.0),
    (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0), (1.0, 0.0, 1.0), (0.0, -1.0, 1.0),
    (1.0, 1.0, 1.0), (-1.0, -1.0, -1.0))
"""A direction per face and off-centre, not normalized, then ties (the last six)."""

LATLONG_DIRECTIONS = (
    (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (-1.0, 0.0, 0.0), (0.0, -1.0, 0.0),
    (0.6, -0.48, 0.64), (-2.0, 3.0, -1.0), (1.0, -1e-9, 0.0), (1.0, -1e-9, 0.5),
    (0.0, 0.0, -3.0), (0.0, 0.0, 2.0), (0.0, 1e-3, -1.0))
"""The axes, general directions (not normalized), just below the seam u = 0, the
poles."""


class WrongAnswer(ValueError):
    """The student's answer is wrong; the message says what is wrong and why."""


def _fmt(values) -> str:
    return "(" + ", ".join(f"{float(x) + 0.0:.4g}" for x in np.ravel(values)) + ")"


def _callable(name: str, value) -> None:
    if not callable(value):
        raise TypeError(f"{name}: expected a function, got {type(value).__name__}")


def _answer_vector(what: str, value, size: int) -> np.ndarray:
    """The student's result as a float vector of ``size``, else WrongAnswer."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise WrongAnswer(f"{what}: expected {size} numbers, got {value!r}") from None
    if array.shape != (size,):
        raise WrongAnswer(f"{what}: expected {size} numbers, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise WrongAnswer(f"{what}: got {_fmt(array)}, which is not finite")
    return array


def _answer_matrix(value) -> np.ndarray:
    """The student's matrix as (4, 4) floats: its type or shape is the argument's
    validation (TypeError/ValueError naming ``matrix``)."""
    array = real_array("matrix", value).astype(np.float64)
    if array.shape != (4, 4):
        raise ValueError(f"matrix: expected a 4x4 matrix, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError("matrix: must be finite")
    return array


def _close(a, b) -> bool:
    return bool(np.allclose(a, b, rtol=0.0, atol=TOLERANCE))


# Cube map face selection ------------------------------------------------------------

def check_cube_face(function: Callable) -> None:
    """The student's ``face(r) -> (face_index, s, t)`` against GL 4.6 table 8.19
    (``softpipe.textures.sampling.cube_face``): the major axis is the component of
    largest magnitude, its sign picks the face (0..5 = +X, -X, +Y, -Y, +Z, -Z), and
    ``s = (sc / |ma| + 1) / 2``, ``t = (tc / |ma| + 1) / 2`` with sc, tc from the table.

    ``function`` is called with r as a tuple of three floats, not normalized. Ties,
    which GL leaves open, follow llvmpipe (and softpipe): Z wins over Y and X, Y over X.
    """
    _callable("function", function)
    for r in CUBE_DIRECTIONS:
        face, s, t = cube_face(*r)
        result = function(r)
        got = _answer_vector(f"face: for r = {_fmt(r)} the result", result, 3)
        if got[0] != int(got[0]) or not 0 <= got[0] <= 5:
            raise WrongAnswer(f"face: for r = {_fmt(r)} the face index must be an "
                              f"integer 0..5, got {got[0]:g}")
        _check_face_index(r, face, int(got[0]))
        _check_face_coords(r, face, (s, t), got[1:])


def _check_face_index(r, face: int, got: int) -> None:
    if got == face:
        return
    axis = _FACE_TABLE[face][0]
    component = r["xyz".index(axis)]
    magnitudes = np.abs(r)
    tie = int(np.sum(magnitudes == magnitudes.max())) > 1
    why = (f"|r_x|, |r_y|, |r_z| tie at {magnitudes.max():g}: GL leaves ties open, "
           "llvmpipe and softpipe take Z over Y over X (strict > when testing X and "
           f"Y): the major axis is {axis}" if tie else
           f"the major axis is {axis} (|r_{axis}| largest)")
    sign = "< 0" if component < 0 else ">= 0"
    raise WrongAnswer(f"face: for r = {_fmt(r)} {why} and r_{axis} {sign}, so the face "
                      f"is {FACE_NAMES[face]} ({face}), not {FACE_NAMES[got]} ({got})")


def _check_face_coords(r, face: int, expected, got) -> None:
    axis, sc, tc = _FACE_TABLE[face]
    where = f"for r = {_fmt(r)} on face {FACE_NAMES[face]} ({face})"
    formula = (f"s = (sc / |ma| + 1) / 2, t = (tc / |ma| + 1) / 2 with sc = {sc}, "
               f"tc = {tc}, ma = r_{axis}")
    if _close(got, expected):
        return
    if _close(got, expected[::-1]):
        raise WrongAnswer(f"face: {where} s and t are swapped: expected "
                          f"{_fmt(expected)}, got {_fmt(got)} ({formula})")
    for k, name, term in ((0, "s", sc), (1, "t", tc)):
        if _close(got[k], expected[k]):
            continue
        if _close(got[k], 1.0 - expected[k]):
            slip = f"the sign of {name}c is wrong (the table has {name}c = {term})"
        elif _close(got[k], 2.0 * expected[k] - 1.0):
            slip = f"{name} is still in [-1, 1]: map {name}c / |ma| to [0, 1] by (x + 1) / 2"
        else:
            slip = formula
        raise WrongAnswer(f"face: {where} {name} = {expected[k]:.4g}, not {got[k]:.4g}: "
                          f"{slip}")


# Lat-long map --------------------------------------------------------------------

def check_latlong_uv(function: Callable) -> None:
    """The student's ``uv(r) -> (u, v)`` against the lat-long map's convention
    (``softpipe.textures.latlong.latlong_coords``): r normalized first,
    ``u = atan2(r_y, r_x) / (2 pi)`` taken into [0, 1), ``v = arccos(-r_z) / pi``, so
    u = 0 is +X (the seam), u = 1/4 is +Y, v = 0 is -Z and v = 1 is +Z. At the poles u
    is not checked (every u is the same point).

    ``function`` is called with r as a tuple of three floats, not normalized.
    """
    _callable("function", function)
    for r in LATLONG_DIRECTIONS:
        expected = np.array(latlong_coords(*r))
        got = _answer_vector(f"uv: for r = {_fmt(r)} the result", function(r), 2)
        where = f"uv: for r = {_fmt(r)}"
        if not abs(got[1] - expected[1]) <= TOLERANCE:
            length = float(np.linalg.norm(r))
            if abs(got[1] - (1.0 - expected[1])) <= TOLERANCE:
                slip = ("you used arccos(r_z): the lecture's v = 0 is -Z, "
                        "rho = arccos(-r_z)")
            elif length != 1.0:
                slip = (f"|r| = {length:.4g}: normalize r before arccos(-r_z)")
            else:
                slip = "v = arccos(-r_z) / pi"
            raise WrongAnswer(f"{where} v = {expected[1]:.4g}, not {got[1]:.4g}: {slip}")
        if np.hypot(r[0], r[1]) == 0.0:            # a pole: u is arbitrary
            continue
        if not 0.0 <= got[0] < 1.0:
            raise WrongAnswer(f"{where} u = {got[0]:.4g} is outside [0, 1): atan2 "
                              "returns (-pi, pi], so add 1 to a negative "
                              "atan2 / (2 pi) (the seam u = 0 is +X)")
        circular = abs(got[0] - expected[0])
        if min(circular, 1.0 - circular) > TOLERANCE:
            if abs(got[0] - (1.0 - expected[0]) % 1.0) <= TOLERANCE:
                slip = "u runs the wrong way (atan2(-r_y, r_x)?): u = 1/4 is +Y"
            elif abs(got[0] - (expected[0] + 0.25) % 1.0) <= TOLERANCE or abs(
                    got[0] - (0.25 - expected[0]) % 1.0) <= TOLERANCE:
                slip = "atan2's arguments are swapped: u = atan2(r_y, r_x) / (2 pi)"
            else:
                slip = "u = atan2(r_y, r_x) / (2 pi), taken into [0, 1)"
            raise WrongAnswer(f"{where} u = {expected[0]:.4g}, not {got[0]:.4g}: {slip}")


# Planar reflection ---------------------------------------------------------------

def _plane(plane) -> tuple[np.ndarray, float]:
    """(unit normal, d / |n|) of ``plane`` = (n_x, n_y, n_z, d), n . x + d = 0."""
    p = finite_vector("plane", plane, 4)
    length = float(np.linalg.norm(p[:3]))
    if length == 0.0:
        raise ValueError("plane: the normal (first three values) must not be zero")
    return p[:3] / length, float(p[3]) / length


def check_reflection_matrix(matrix, plane) -> None:
    """The student's 4x4 mirror matrix (column vectors: x' = M x) for ``plane`` =
    (n_x, n_y, n_z, d), the plane n . x + d = 0, against
    :func:`softpipe.transforms.planar_reflection`:
    ``M = [[I - 2 n n^T, 2 (n . p) n], [0, 1]]`` for unit n and p on the plane.

    Checked in the order a derivation goes: the last row is (0, 0, 0, 1); the normal
    direction turns over (M n = -n); det M = -1 (facing flips, so culling must swap);
    points of the plane stay put; mirroring twice is the identity (M M = I).
    """
    m = _answer_matrix(matrix)
    n, d = _plane(plane)
    point = -d * n
    expected = planar_reflection(n, point)
    if _close(m, expected):
        return
    if _close(m.T, expected):
        raise WrongAnswer("matrix: this is the transpose of M: with column vectors "
                          "(x' = M x) the translation 2 (n . p) n is the last column, "
                          "and the last row is (0, 0, 0, 1)")
    if not _close(m[3], (0.0, 0.0, 0.0, 1.0)):
        raise WrongAnswer(f"matrix: the last row is {_fmt(m[3])}, not (0, 0, 0, 1): a "
                          "mirror is affine (and x' = M x takes column vectors)")
    image = m[:3, :3] @ n
    if not _close(image, -n):
        hint = (" (I - n n^T: the 2 is missing)" if _close(image, 0.0) else
                " (is n normalized?)" if _close(image, -np.linalg.norm(image) * n) else "")
        raise WrongAnswer(f"matrix: M n = {_fmt(image)}, not -n = {_fmt(-n)} for the unit "
                          f"normal n: the linear part must be I - 2 n n^T{hint}")
    det = float(np.linalg.det(m))
    if abs(det + 1.0) > TOLERANCE:
        raise WrongAnswer(f"matrix: det M = {det:.4g}, not -1: a mirror keeps lengths "
                          "and flips orientation")
    u = np.cross(n, (1.0, 0.0, 0.0) if abs(n[0]) < 0.9 else (0.0, 1.0, 0.0))
    for q in (point, point + u, point + np.cross(n, u)):
        moved = m[:3, :3] @ q + m[:3, 3]
        if not _close(moved, q):
            raise WrongAnswer(
                f"matrix: the plane's point {_fmt(q)} maps to {_fmt(moved)}: points of "
                f"the mirror stay put, so the translation must be 2 (n . p) n = "
                f"{_fmt(expected[:3, 3])} (p = {_fmt(point)} on the plane), not "
                f"{_fmt(m[:3, 3])}")
    twice = m @ m
    if not _close(twice, np.eye(4)):
        raise WrongAnswer(f"matrix: M M = {_fmt(twice)}, not I: mirroring twice must "
                          "give back every point")
    raise WrongAnswer(f"matrix: expected {_fmt(expected)} (row by row), got {_fmt(m)}")


# Projected shadow ----------------------------------------------------------------

def check_shadow_matrix(matrix, light) -> None:
    """The student's 4x4 matrix (column vectors: x' = M x) projecting points from
    ``light`` onto the ground y = 0, against the lecture's
    :func:`softpipe.lecture.shadow.shadow_matrix` (the transpose of its C array is
    :func:`softpipe.transforms.projected_shadow`'s math matrix).

    Similar triangles: a point p below a point light l lands where the ray from l
    through p meets y = 0, ``x' = (l_y p_x - l_x p_y) / (l_y - p_y)`` and
    ``z' = (l_y p_z - l_z p_y) / (l_y - p_y)``; the common denominator goes into w, so
    ``M = [[l_y, -l_x, 0, 0], [0, 0, 0, 0], [0, -l_z, l_y, 0], [0, -1, 0, l_y]]``. For a
    directional light (l_w = 0, light coming from direction l) ``x' = p_x - l_x p_y /
    l_y`` and w = l_y. Homogeneous, so any positive multiple of M is right; a negative
    one is not: then w < 0 for every point below the light, and clipping (which keeps
    -w <= x, y, z <= w) removes the whole shadow. With the right sign, points at or above
    a point light's height get w <= 0 (the "anti-shadow", behind the light) and are
    clipped, as they should be.

    ``light``: (l_x, l_y, l_z) for a point light or (l_x, l_y, l_z, l_w) with l_w 1 or
    0, l_y > 0 (above the ground).
    """
    m = _answer_matrix(matrix)
    light = finite_vector("light", light, (3, 4))
    if light.shape[0] == 3:
        light = np.append(light, 1.0)
    if not light[1] > 0.0:
        raise ValueError(f"light: must be above the ground y = 0 (l_y > 0), got "
                         f"{_fmt(light)}")
    expected = shadow_matrix(light).T
    scale = float(np.sum(m * expected) / np.sum(expected * expected))
    if _close(m / scale if scale else m, expected):
        if scale > 0.0:
            return
        raise WrongAnswer(f"matrix: this is {scale:.4g} times the shadow matrix: a "
                          "negative multiple gives w < 0 to every point below the "
                          "light, and clipping (-w <= x, y, z <= w) removes the whole "
                          "shadow; use a positive multiple, w = l_y - p_y")
    scale_t = float(np.sum(m.T * expected) / np.sum(expected * expected))
    if scale_t and _close(m.T / scale_t, expected):
        raise WrongAnswer("matrix: this is the transpose of the shadow matrix: with "
                          "column vectors (x' = M x) w = l_y - p_y is the last row "
                          "(0, -1, 0, l_y); the listing's GLfloat shadowMat[4][4] is "
                          "column-major, so its row k is column k here")
    for p in np.array([(1.0, 2.0, 3.0, 1.0), (-2.0, 0.5, 1.0, 1.0), (0.0, 0.0, 0.0, 1.0),
                       (3.0, 1.0, -2.0, 1.0)]):
        if light[3] != 0.0 and p[1] >= light[1]:
            continue
        if light[3] == 0.0:
            shadow = p[:3] - (p[1] / light[1]) * light[:3]
            rule = "p - (p_y / l_y) l (directional light)"
        else:
            t = light[1] / (light[1] - p[1])
            shadow = light[:3] + t * (p[:3] - light[:3])
            rule = "x' = (l_y p_x - l_x p_y) / (l_y - p_y), likewise z', y' = 0"
        image = m @ p
        got = image[:3] / image[3] if image[3] else image[:3]
        if image[3] <= 0.0 or not _close(got, shadow):
            at = (f"w = {image[3]:.4g} <= 0 (clipped away: w must be l_y - p_y "
                  f"= {light[1] - p[1]:.4g} or a positive multiple)" if image[3] <= 0.0
                  else f"{_fmt(got)} after the divide by w")
            raise WrongAnswer(f"matrix: the point {_fmt(p[:3])} maps to {at}; its "
                              f"shadow is at {_fmt(shadow)} by similar triangles: "
                              f"{rule}")
    raise WrongAnswer(f"matrix: it projects the test points right but is not a multiple "
                      f"of the shadow matrix {_fmt(expected)} (row by row)")


# Bump mapping, variant 1 ---------------------------------------------------------

BUMP_CASES = (
    ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), 0.3, -0.5),
    ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), -2.0, 0.25),
    ((0.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0), 0.4, 0.1),
    ((0.6, 0.0, 0.8), (0.8, 0.0, -0.6), (0.0, 1.0, 0.0), -0.2, 0.7),
    ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), 0.0, 0.0),
)
"""(n, u, v, b_u, b_v): the tangent frame (u = +s, v = +t, n = +z) first, then tilted
frames."""


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def check_bump_offsets(function: Callable) -> None:
    """The student's ``perturb(n, u, v, b_u, b_v) -> n'`` against bump mapping variant 1
    (the lecture's section 2): signed offsets scale the two unit vectors u, v
    perpendicular to the normal n, ``n' = normalize(n + b_u u + b_v v)``; in tangent
    space (u = +x, v = +y, n = +z) that is normalize(b_u, b_v, 1), what
    ``softpipe.textures.normal_maps.normal_map_from_offsets`` stores.

    ``function`` is called with n, u, v as (3,) float arrays and b_u, b_v as floats.
    """
    _callable("function", function)
    for case in BUMP_CASES:
        n, u, v = (np.array(vector) for vector in case[:3])
        bu, bv = case[3], case[4]
        expected = _unit(n + bu * u + bv * v)
        if n[2] == 1.0 and u[0] == 1.0 and v[1] == 1.0:    # tangent space: softpipe's map
            texel = normal_map_from_offsets([[bu]], [[bv]]).levels[0][0, 0, :3]
            expected = 2.0 * np.asarray(texel, dtype=np.float64) - 1.0
        where = (f"bump: for n = {_fmt(n)}, u = {_fmt(u)}, v = {_fmt(v)}, "
                 f"b_u = {bu:g}, b_v = {bv:g}")
        got = _answer_vector(f"{where} the result", function(n.copy(), u.copy(),
                                                              v.copy(), bu, bv), 3)
        if _close(got, expected):
            continue
        raw = n + bu * u + bv * v
        length = float(np.linalg.norm(got))
        if _close(got, raw):
            slip = (f"n + b_u u + b_v v is not normalized (|n'| = {length:.4g}): "
                    "divide by its length")
        elif _close(got, _unit(n - bu * u - bv * v)):
            slip = "the offsets have the wrong sign: n' = n + b_u u + b_v v"
        elif _close(got, _unit(n + bv * u + bu * v)):
            slip = "b_u and b_v are swapped: b_u scales u, b_v scales v"
        elif abs(length - 1.0) > TOLERANCE:
            slip = f"|n'| = {length:.4g}, not 1: n' must be normalized"
        else:
            slip = "n' = normalize(n + b_u u + b_v v)"
        raise WrongAnswer(f"{where} n' = {_fmt(expected)}, not {_fmt(got)}: {slip}")
