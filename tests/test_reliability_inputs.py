"""Input reliability: values the state calls, meshes and loaders used to accept (or fail
on with a foreign exception) although they should refuse them, and arrays they shared
with the caller. Each test's docstring names the defect it guards against."""

from __future__ import annotations

import decimal

import numpy as np
import pytest

import softpipe as sp
from softpipe.programs.fixed_function import vertex_color

TRIANGLE = np.array([[-0.8, -0.8, 0.0], [0.8, -0.8, 0.0], [0.0, 0.8, 0.0]])


@pytest.fixture
def ctx():
    return sp.Context(8, 8)


# ======================================================================================
# State calls
# ======================================================================================

OVERFLOWING_MATRIX_CALLS = [
    # (id, calls that build the matrix up, the call that would overflow it, its name)
    ("scale", lambda c: c.scale(1e200, 1e200, 1e200), lambda c: c.scale(1e200, 1, 1),
     "scale"),
    ("translate", lambda c: c.translate(1e308, 0, 0), lambda c: c.translate(1e308, 0, 0),
     "translate"),
    ("translate-after-scale", lambda c: c.scale(1e200, 1, 1),
     lambda c: c.translate(1e300, 0, 0), "translate"),
    ("rotate", lambda c: c.load_matrix([1.5e308, 0, 0, 0, 1.5e308, 1, 0, 0] + [0] * 8),
     lambda c: c.rotate(45, 0, 0, 1), "rotate"),
    ("frustum-width-1e-320", lambda c: None, lambda c: c.frustum(0, 1e-320, -1, 1, 1, 2),
     "frustum"),
    ("ortho-depth-1e-320", lambda c: None, lambda c: c.ortho(-1, 1, -1, 1, 0, 1e-320),
     "ortho"),
    ("perspective-aspect-1e-320", lambda c: None, lambda c: c.perspective(60, 1e-320, 1, 2),
     "perspective"),
    ("look_at-far-eye", lambda c: None,
     lambda c: c.look_at((1.7e308,) * 3, (0, 0, 0), (0, 1, 0)), "look_at"),
    ("mult_matrix", lambda c: c.load_matrix(np.full(16, 1e300)),
     lambda c: c.mult_matrix(np.eye(4) * 1e300), "mult_matrix"),
]


@pytest.mark.parametrize("build, call, name", [case[1:] for case in OVERFLOWING_MATRIX_CALLS],
                         ids=[case[0] for case in OVERFLOWING_MATRIX_CALLS])
def test_a_matrix_call_that_would_overflow_is_refused(ctx, build, call, name):
    """Defect: finite arguments whose matrix (or product with the current one) overflows
    to inf or NaN were accepted, leaving a current matrix that poisons every draw."""
    build(ctx)
    before = ctx.get_matrix()
    assert np.all(np.isfinite(before))
    with pytest.raises(ValueError, match=rf"^{name}: .*overflow"):
        call(ctx)
    np.testing.assert_array_equal(ctx.get_matrix(), before)


def test_a_draw_whose_projection_times_modelview_overflows_is_refused(ctx):
    """Defect: two finite matrices whose product overflows reached the vertex program
    as an infinite modelViewProj."""
    ctx.scale(1e200, 1e200, 1e200)
    ctx.matrix_mode(sp.PROJECTION)
    ctx.scale(1e200, 1e200, 1e200)
    with pytest.raises(ValueError, match=r"^draw: .*overflow"):
        ctx.draw(sp.Mesh(TRIANGLE, [[0, 1, 2]]))


@pytest.mark.parametrize("axis", [(1e308, 1e308, 0.0), (5e-324, 5e-324, 0.0),
                                  (1e-200, 1e-200, 0.0)], ids=["huge", "subnormal", "tiny"])
def test_rotate_normalizes_huge_and_tiny_axes(ctx, axis):
    """Defect: |axis| overflowed (1e308) or underflowed (5e-324), giving a zero matrix or
    refusing a nonzero axis; the axis is now scaled by its largest component first."""
    ctx.rotate(90, *axis)
    expected = sp.transforms.rotation(90, 1, 1, 0)
    np.testing.assert_allclose(ctx.get_matrix(), expected, atol=1e-15)


BAD_NUMBERS = [
    ("complex", np.complex128(0.5 + 0.5j), "complex"),
    ("complex-real", np.complex64(1.0), "complex"),
    ("bool", True, "bool"),
    ("numpy-bool", np.bool_(False), "bool"),
    ("str", "0.5", "str"),
    ("decimal", decimal.Decimal("0.5"), "Decimal"),
]

VECTOR_CALLS = [
    # (id, call(ctx, bad value), parameter)
    ("color", lambda c, v: c.color(v, 0, 0), "color"),
    ("clear_color", lambda c, v: c.clear_color(0, v, 0, 1), "clear_color"),
    ("blend_color", lambda c, v: c.blend_color(0, 0, v, 1), "blend_color"),
    ("light", lambda c, v: c.light(sp.LIGHT0, sp.DIFFUSE, (v, 1, 1, 1)), "value"),
    ("light_model", lambda c, v: c.light_model(sp.LIGHT_MODEL_AMBIENT, [v, 0, 0, 1]), "value"),
    ("material", lambda c, v: c.material(sp.FRONT, sp.AMBIENT, (v, 0, 0, 1)), "value"),
    ("look_at", lambda c, v: c.look_at((0, 0, v), (0, 0, -5), (0, 1, 0)), "eye"),
    ("mult_matrix", lambda c, v: c.mult_matrix([v] + [0.0] * 15), "m"),
]


@pytest.mark.parametrize("value, kind", [case[1:] for case in BAD_NUMBERS],
                         ids=[case[0] for case in BAD_NUMBERS])
@pytest.mark.parametrize("call, parameter", [case[1:] for case in VECTOR_CALLS],
                         ids=[case[0] for case in VECTOR_CALLS])
def test_bools_strings_decimals_and_complex_numbers_are_not_numbers(ctx, call, parameter,
                                                                    value, kind):
    """Defect: the vector calls' np.asarray(..., dtype=float) turned True into 1.0, "0.5"
    and Decimal("0.5") into 0.5 and dropped the imaginary part of complex numbers."""
    with pytest.raises(TypeError, match=rf"^{parameter}: .*{kind}"):
        call(ctx, value)


@pytest.mark.parametrize("call, parameter", [
    (lambda c: c.translate(np.complex128(1 + 2j), 0, 0), "x"),
    (lambda c: c.rotate(np.complex64(30), 0, 0, 1), "angle_degrees"),
    (lambda c: c.polygon_offset(1.0, np.complex128(1)), "units"),
], ids=["translate", "rotate", "polygon_offset"])
def test_numpy_complex_scalars_are_not_real_numbers(ctx, call, parameter):
    """Defect: finite_scalar accepted every np.number, complex ones too, and float()
    dropped the imaginary part with only a ComplexWarning."""
    with pytest.raises(TypeError, match=rf"^{parameter}: .*complex"):
        call(ctx)


@pytest.mark.parametrize("array", [np.ones(4, dtype=bool), np.ones(4, dtype=complex),
                                   np.array(["1", "1", "1", "1"])], ids=["bool", "complex", "str"])
def test_arrays_of_bools_strings_or_complex_numbers_are_not_vectors(ctx, array):
    """Defect: the same conversions for whole arrays (a light colour, a matrix)."""
    with pytest.raises(TypeError, match=r"^value: "):
        ctx.light(sp.LIGHT0, sp.DIFFUSE, array)
    with pytest.raises(TypeError, match=r"^m: "):
        ctx.load_matrix(np.resize(array, 16))


def test_real_numbers_of_every_kind_are_still_accepted(ctx):
    """The other side of the two tests above: ints, floats, NumPy real scalars and real
    arrays, mixed, still work. Defect: a float64 array given as a vector (a light's
    colour) was kept, not copied, so the caller's later edits changed the light."""
    ctx.color(np.float32(0.5), np.int64(1), 0, np.uint8(1))
    np.testing.assert_array_equal(ctx.builtin_uniforms()["color"], [0.5, 1, 0, 1])
    diffuse = np.array([1, 0.5, 0.25, 1])
    ctx.light(sp.LIGHT0, sp.DIFFUSE, diffuse)
    diffuse[0] = 0.0
    np.testing.assert_array_equal(ctx.lighting.lights[0].diffuse, [1, 0.5, 0.25, 1])
    ctx.material(sp.FRONT, sp.SPECULAR, np.array([1, 1, 1, 1], dtype=np.int32))
    ctx.translate(np.float16(1), 2, np.int8(3))
    ctx.load_matrix(list(np.eye(4).ravel()))


# ======================================================================================
# Shared arrays
# ======================================================================================

def test_a_mesh_keeps_read_only_copies_of_its_arrays(ctx):
    """Defect: a Mesh kept the caller's arrays, so setting an index to -1 after
    construction bypassed the checks and reached the Numba stages."""
    positions, triangles = TRIANGLE.copy(), np.array([[0, 1, 2]])
    mesh = sp.Mesh(positions, triangles, colors=np.ones((3, 4)))
    ctx.draw(mesh)
    first = ctx.read_pixels()
    triangles[0, 1] = -1
    positions[:] = 5.0
    for array in (mesh.positions, mesh.triangles, mesh.colors):
        assert not array.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 0
    ctx.clear(sp.COLOR_BUFFER_BIT)
    ctx.draw(mesh)
    np.testing.assert_array_equal(ctx.read_pixels(), first)
    np.testing.assert_array_equal(mesh.triangles, [[0, 1, 2]])


def test_a_vertex_program_cannot_change_the_mesh(ctx):
    """Defect: the attribute arrays a vertex program received were the mesh's own, so a
    program that edited them in place changed the mesh for the next draw."""
    blocked = []

    def shrinking(attributes, uniforms):
        try:
            attributes["position"][:, :2] *= 0.5
            attributes["color"][:] = 0.0
        except ValueError:
            blocked.append(True)
        color = attributes["color"]
        return sp.VertexOutput(attributes["position"] @ uniforms["modelViewProj"].T,
                               {"color": color})

    program = sp.Program(shrinking, vertex_color)
    positions = np.hstack([TRIANGLE, np.ones((3, 1))])          # (N, 4): no copy to add w
    mesh = sp.Mesh(positions, [[0, 1, 2]], colors=np.ones((3, 4)))
    ctx.draw(mesh, program)
    first = ctx.read_pixels()
    ctx.clear(sp.COLOR_BUFFER_BIT)
    ctx.draw(mesh, program)
    np.testing.assert_array_equal(ctx.read_pixels(), first)
    np.testing.assert_array_equal(mesh.positions, positions)
    np.testing.assert_array_equal(mesh.colors, np.ones((3, 4)))
    assert blocked == [True, True]
    assert all(not a.flags.writeable for a in sp.Mesh(TRIANGLE, [[0, 1, 2]]).attributes().values())
