"""The exercise checkers (softpipe.teaching.exercises): each accepts a right answer,
written here from the formula (not by calling softpipe), and rejects typical wrong ones
with a message that names the slip."""

import math

import numpy as np
import pytest

from softpipe.teaching.exercises import (
    WrongAnswer,
    check_bump_offsets,
    check_cube_face,
    check_latlong_uv,
    check_reflection_matrix,
    check_shadow_matrix,
)


def test_wrong_answer_is_a_value_error():
    assert issubclass(WrongAnswer, ValueError)


# Cube map face ------------------------------------------------------------------

def cube_face_answer(r, ignore_y_sign=False, swap_st=False, tie_x_first=False):
    """Table 8.19 written out; the flags are the typical slips."""
    x, y, z = r
    ax, ay, az = abs(x), abs(y), abs(z)
    if (ax >= ay and ax >= az) if tie_x_first else (ax > ay and ax > az):
        face, sc, tc, ma = (1, z, -y, ax) if x < 0 else (0, -z, -y, ax)
    elif ay > az:
        negative = y < 0 and not ignore_y_sign
        face, sc, tc, ma = (3, x, -z, ay) if negative else (2, x, z, ay)
    else:
        face, sc, tc, ma = (5, -x, -y, az) if z < 0 else (4, x, -y, az)
    s, t = (sc / ma + 1) / 2, (tc / ma + 1) / 2
    return (face, t, s) if swap_st else (face, s, t)


def test_cube_face_accepts_table_8_19():
    check_cube_face(cube_face_answer)


def test_cube_face_names_the_wrong_sign():
    with pytest.raises(WrongAnswer, match=r"face: for r = \(0.2, -0.9, 0.3\) the major "
                       r"axis is y \(\|r_y\| largest\) and r_y < 0, so the face is -Y "
                       r"\(3\), not \+Y \(2\)"):
        check_cube_face(lambda r: cube_face_answer(r, ignore_y_sign=True))


def test_cube_face_names_swapped_coordinates_and_ties():
    with pytest.raises(WrongAnswer, match="s and t are swapped"):
        check_cube_face(lambda r: cube_face_answer(r, swap_st=True))
    with pytest.raises(WrongAnswer, match="tie.*Z over Y over X"):
        check_cube_face(lambda r: cube_face_answer(r, tie_x_first=True))


def test_cube_face_names_a_wrong_table_entry():
    def wrong_tc(r):                      # +X with tc = +r_y instead of -r_y
        face, s, t = cube_face_answer(r)
        return (face, s, 1 - t) if face == 0 else (face, s, t)
    with pytest.raises(WrongAnswer, match=r"sign of tc is wrong \(the table has tc = -r_y\)"):
        check_cube_face(wrong_tc)


def test_cube_face_refuses_a_non_function_and_a_bad_result():
    with pytest.raises(TypeError, match="function: expected a function"):
        check_cube_face((0, 0.5, 0.5))
    with pytest.raises(WrongAnswer, match="expected 3 numbers"):
        check_cube_face(lambda r: (0, 0.5))


# Lat-long -----------------------------------------------------------------------

def latlong_answer(r, z_pole_flipped=False, no_wrap=False, normalize=True):
    x, y, z = r
    length = math.sqrt(x * x + y * y + z * z) if normalize else 1.0
    x, y, z = x / length, y / length, z / length
    u = math.atan2(y, x) / (2 * math.pi)
    if u < 0 and not no_wrap:
        u += 1
    argument = z if z_pole_flipped else -z
    return u, math.acos(max(-1.0, min(1.0, argument))) / math.pi


def test_latlong_accepts_the_convention():
    check_latlong_uv(latlong_answer)


def test_latlong_names_the_pole_the_seam_and_normalization():
    with pytest.raises(WrongAnswer, match=r"arccos\(r_z\).*v = 0 is -Z"):
        check_latlong_uv(lambda r: latlong_answer(r, z_pole_flipped=True))
    with pytest.raises(WrongAnswer, match=r"outside \[0, 1\).*add 1"):
        check_latlong_uv(lambda r: latlong_answer(r, no_wrap=True))
    with pytest.raises(WrongAnswer, match="normalize r"):
        check_latlong_uv(lambda r: latlong_answer(r, normalize=False))


def test_latlong_names_swapped_atan2_arguments():
    def swapped(r):
        u = math.atan2(r[0], r[1]) / (2 * math.pi) % 1.0
        return u, latlong_answer(r)[1]
    with pytest.raises(WrongAnswer, match="atan2's arguments are swapped"):
        check_latlong_uv(swapped)


# Reflection matrix --------------------------------------------------------------

PLANE = (0.0, 2.0, 0.0, -3.0)          # 2y - 3 = 0: the mirror y = 1.5


def mirror_y(height):
    """The mirror of the plane y = height by hand: y' = 2 h - y."""
    return np.array([[1.0, 0, 0, 0], [0, -1, 0, 2 * height], [0, 0, 1, 0], [0, 0, 0, 1]])


def test_reflection_accepts_the_mirror():
    check_reflection_matrix(mirror_y(1.5), PLANE)
    n = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)         # x + y = 1: p = (0.5, 0.5, 0)
    m = np.eye(4)
    m[:3, :3] -= 2 * np.outer(n, n)
    m[:3, 3] = 2 * (1 / math.sqrt(2)) * n
    check_reflection_matrix(m.tolist(), (1.0, 1.0, 0.0, -1.0))


def test_reflection_names_typical_slips():
    with pytest.raises(WrongAnswer, match="transpose"):
        check_reflection_matrix(mirror_y(1.5).T, PLANE)
    with pytest.raises(WrongAnswer, match=r"maps to .*translation must be 2 \(n \. p\) n"):
        check_reflection_matrix(mirror_y(0.0), PLANE)          # the translation forgotten
    missing_two = np.eye(4)
    missing_two[1, 1] = 0.0                                  # I - n n^T
    with pytest.raises(WrongAnswer, match="the 2 is missing"):
        check_reflection_matrix(missing_two, PLANE)
    with pytest.raises(WrongAnswer, match="det M = 1"):
        check_reflection_matrix(np.diag([-1.0, 1.0, 1.0, 1.0]) @ mirror_y(1.5), PLANE)


def test_reflection_validates_its_arguments():
    with pytest.raises(ValueError, match="matrix: expected a 4x4"):
        check_reflection_matrix(np.eye(3), PLANE)
    with pytest.raises(TypeError, match="matrix"):
        check_reflection_matrix("eye", PLANE)
    with pytest.raises(ValueError, match="plane: the normal"):
        check_reflection_matrix(np.eye(4), (0, 0, 0, 1))


# Shadow matrix ------------------------------------------------------------------

LIGHT = (2.0, 10.0, -1.0)


def similar_triangles(light):
    """x' = (l_y x - l_x y) / (l_y - y), z' = (l_y z - l_z y) / (l_y - y), y' = 0."""
    lx, ly, lz = light
    return np.array([[ly, -lx, 0, 0], [0, 0, 0, 0], [0, -lz, ly, 0], [0, -1, 0, ly]])


def test_shadow_accepts_any_positive_multiple():
    check_shadow_matrix(similar_triangles(LIGHT), LIGHT)
    check_shadow_matrix(similar_triangles(LIGHT) / LIGHT[1], LIGHT + (1.0,))
    directional = np.array([[1, -0.2, 0, 0], [0, 0, 0, 0], [0, 0.5, 1, 0], [0, 0, 0, 1]])
    check_shadow_matrix(directional, (0.2, 1.0, -0.5, 0.0))     # x' = x - l_x y / l_y


def test_shadow_names_typical_slips():
    with pytest.raises(WrongAnswer, match="transpose.*column-major"):
        check_shadow_matrix(similar_triangles(LIGHT).T, LIGHT)
    with pytest.raises(WrongAnswer, match="negative multiple.*removes the whole shadow"):
        check_shadow_matrix(-similar_triangles(LIGHT), LIGHT)
    sign_error = similar_triangles(LIGHT)
    sign_error[0, 1] = LIGHT[0]                                  # +l_x y
    with pytest.raises(WrongAnswer, match=r"its shadow is at .*similar triangles"):
        check_shadow_matrix(sign_error, LIGHT)


def test_shadow_validates_the_light():
    with pytest.raises(ValueError, match="light: must be above"):
        check_shadow_matrix(np.eye(4), (0.0, -1.0, 0.0))
    with pytest.raises(ValueError, match="light: expected 3 or 4"):
        check_shadow_matrix(np.eye(4), (0.0, 1.0))


# Bump offsets -------------------------------------------------------------------

def perturb(n, u, v, bu, bv):
    p = n + bu * u + bv * v
    return p / np.linalg.norm(p)


def test_bump_accepts_variant_1():
    check_bump_offsets(perturb)


def test_bump_names_typical_slips():
    with pytest.raises(WrongAnswer, match="not normalized"):
        check_bump_offsets(lambda n, u, v, bu, bv: n + bu * u + bv * v)
    with pytest.raises(WrongAnswer, match="wrong sign"):
        check_bump_offsets(lambda n, u, v, bu, bv: perturb(n, u, v, -bu, -bv))
    with pytest.raises(WrongAnswer, match="swapped"):
        check_bump_offsets(lambda n, u, v, bu, bv: perturb(n, u, v, bv, bu))
    with pytest.raises(TypeError, match="function"):
        check_bump_offsets(None)
