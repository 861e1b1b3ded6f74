"""Bad input is refused at the public boundary with a ValueError or TypeError whose
message names the parameter (softpipe/validation.py: "every error names the parameter
it is about"), before any Numba stage can see it.

Where a name is short or common (``m``, ``x``), the pattern is anchored or a word match
so that it cannot match some other word of the message by accident. For the calls that
take a colour as four numbers (``color``, ``clear_color``, ``blend_color``) the message
may name the call instead of one component.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import softpipe as sp
from softpipe.textures import Texture2D, texture_2d_lod

NAN, INF = float("nan"), float("inf")
POSITIONS = np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]])
TRIANGLES = np.array([[0, 1, 2]])


def triangle(**fields) -> dict:
    """The fields of a valid one-triangle mesh, with ``fields`` replaced."""
    mesh = {"positions": POSITIONS.copy(), "triangles": TRIANGLES.copy()}
    mesh.update(fields)
    return mesh


def names(parameter: str) -> str:
    """A pattern matching ``parameter`` as a whole word of the message."""
    return rf"(?<![\w']){re.escape(parameter)}(?![\w'])"


@pytest.fixture
def ctx():
    return sp.Context(8, 8)


# ======================================================================================
# Meshes
# ======================================================================================

def with_value(array, index, value):
    array = np.array(array, dtype=np.float64)
    array[index] = value
    return array


BAD_MESHES = [
    # (id, fields, exception, parameter)
    ("nan-position", dict(positions=with_value(POSITIONS, (1, 0), NAN)), ValueError, "positions"),
    ("inf-position", dict(positions=with_value(POSITIONS, (2, 2), INF)), ValueError, "positions"),
    ("-inf-position-w", dict(positions=np.hstack([POSITIONS, [[1.0], [-INF], [1.0]]])),
     ValueError, "positions"),
    ("positions-Nx2", dict(positions=POSITIONS[:, :2]), ValueError, "positions"),
    ("positions-Nx5", dict(positions=np.hstack([POSITIONS, np.ones((3, 2))])), ValueError,
     "positions"),
    ("positions-1d", dict(positions=POSITIONS.ravel()), ValueError, "positions"),
    ("positions-strings", dict(positions=np.array([["a", "b", "c"]] * 3)), TypeError,
     "positions"),
    ("positions-ragged", dict(positions=[[0.0, 0.0, 0.0], [1.0, 0.0], [0.0, 1.0, 0.0]]),
     (TypeError, ValueError), "positions"),
    ("positions-complex", dict(positions=POSITIONS.astype(complex)), TypeError, "positions"),
    ("index-negative", dict(triangles=np.array([[0, -1, 2]])), ValueError, "triangles"),
    ("index-too-large", dict(triangles=np.array([[0, 1, 3]])), ValueError, "triangles"),
    ("index-huge", dict(triangles=np.array([[0, 1, 2**40]])), ValueError, "triangles"),
    ("triangles-Tx4", dict(triangles=np.array([[0, 1, 2, 0]])), ValueError, "triangles"),
    ("triangles-Tx2", dict(triangles=np.array([[0, 1]])), ValueError, "triangles"),
    ("triangles-flat", dict(triangles=np.array([0, 1, 2])), ValueError, "triangles"),
    ("triangles-float", dict(triangles=np.array([[0.0, 1.0, 2.0]])), TypeError, "triangles"),
    ("triangles-strings", dict(triangles=np.array([["0", "1", "2"]])), TypeError, "triangles"),
    ("triangles-bool", dict(triangles=np.array([[True, False, True]])), TypeError, "triangles"),
    ("normals-too-few", dict(normals=np.zeros((2, 3))), ValueError, "normals"),
    ("normals-too-many", dict(normals=np.zeros((4, 3))), ValueError, "normals"),
    ("normals-Nx2", dict(normals=np.zeros((3, 2))), ValueError, "normals"),
    ("normals-nan", dict(normals=with_value(np.zeros((3, 3)), (0, 2), NAN)), ValueError,
     "normals"),
    ("normals-strings", dict(normals=np.array([["x", "y", "z"]] * 3)), TypeError, "normals"),
    ("texcoords-Nx3", dict(texcoords=np.zeros((3, 3))), ValueError, "texcoords"),
    ("texcoords-inf", dict(texcoords=with_value(np.zeros((3, 2)), (1, 1), INF)), ValueError,
     "texcoords"),
    ("colors-Nx5", dict(colors=np.zeros((3, 5))), ValueError, "colors"),
    ("colors-too-few", dict(colors=np.zeros((2, 4))), ValueError, "colors"),
    ("colors-nan", dict(colors=with_value(np.zeros((3, 4)), (2, 3), NAN)), ValueError, "colors"),
]


@pytest.mark.parametrize("fields, error, parameter", [case[1:] for case in BAD_MESHES],
                         ids=[case[0] for case in BAD_MESHES])
def test_bad_mesh_arrays_are_refused_naming_the_field(ctx, fields, error, parameter):
    with pytest.raises(error, match=names(parameter)):
        sp.Mesh(**triangle(**fields))
    # the same arrays in a dict mesh, through draw
    with pytest.raises(error, match=names(parameter)):
        ctx.draw(triangle(**fields))


def test_a_valid_mesh_is_accepted(ctx):
    """The baseline of the cases above: one change away from each of them."""
    mesh = sp.Mesh(**triangle(normals=np.zeros((3, 3)), texcoords=np.zeros((3, 2)),
                             colors=np.ones((3, 4))))
    ctx.draw(mesh)
    ctx.draw(triangle(triangles=np.array([[0, 1, 2]], dtype=np.uint8)))
    assert ctx.read_pixels()[4, 4, 3] == 255


def test_bad_mesh_objects(ctx):
    with pytest.raises(ValueError, match=names("mesh")):
        ctx.draw(triangle(uvs=np.zeros((3, 2))))                 # unknown field
    with pytest.raises(TypeError, match=names("mesh")):
        ctx.draw([POSITIONS, TRIANGLES])
    with pytest.raises(TypeError, match=names("mesh")):
        sp.as_mesh("bunny.obj")


def test_a_bare_glsl_program_is_refused_by_softpipes_pipeline(ctx):
    """A GLSLProgram has no NumPy/Numba half: only the GL device draws it, and softpipe's
    pipeline says so instead of failing inside the draw."""
    from softpipe.programs.glsl import GLSLProgram
    shaders = GLSLProgram("#version 330 core\nvoid main() {}\n",
                          "#version 330 core\nvoid main() {}\n")
    with pytest.raises(TypeError, match=r"program: a bare GLSLProgram draws on the GL device"):
        ctx.draw(triangle(), program=shaders)


# ======================================================================================
# Enumerants
# ======================================================================================

BAD_ENUM = 0x1234

ENUM_CALLS = [
    # (id, call(ctx), parameter)
    ("enable", lambda c: c.enable(BAD_ENUM), "cap"),
    ("disable", lambda c: c.disable(BAD_ENUM), "cap"),
    ("is_enabled", lambda c: c.is_enabled(BAD_ENUM), "cap"),
    ("enable-LIGHT8", lambda c: c.enable(sp.LIGHT0 + 8), "cap"),
    ("enable-a-func", lambda c: c.enable(sp.LESS), "cap"),
    ("depth_func", lambda c: c.depth_func(sp.LESS + 100), "func"),
    ("depth_func-op", lambda c: c.depth_func(sp.KEEP), "func"),
    ("stencil_func", lambda c: c.stencil_func(sp.ALWAYS + 1, 0, 0xFF), "func"),
    ("stencil_op-sfail", lambda c: c.stencil_op(BAD_ENUM, sp.KEEP, sp.KEEP), "sfail"),
    ("stencil_op-dpfail", lambda c: c.stencil_op(sp.KEEP, sp.LESS, sp.KEEP), "dpfail"),
    ("stencil_op-dppass", lambda c: c.stencil_op(sp.KEEP, sp.KEEP, sp.ONE), "dppass"),
    ("blend_func-sfactor", lambda c: c.blend_func(BAD_ENUM, sp.ZERO), "sfactor"),
    ("blend_func-dfactor", lambda c: c.blend_func(sp.ONE, sp.KEEP), "dfactor"),
    ("blend_func_separate-src_rgb",
     lambda c: c.blend_func_separate(BAD_ENUM, sp.ZERO, sp.ONE, sp.ZERO), "src_rgb"),
    ("blend_func_separate-dst_rgb",
     lambda c: c.blend_func_separate(sp.ONE, BAD_ENUM, sp.ONE, sp.ZERO), "dst_rgb"),
    ("blend_func_separate-src_alpha",
     lambda c: c.blend_func_separate(sp.ONE, sp.ZERO, BAD_ENUM, sp.ZERO), "src_alpha"),
    ("blend_func_separate-dst_alpha",
     lambda c: c.blend_func_separate(sp.ONE, sp.ZERO, sp.ONE, BAD_ENUM), "dst_alpha"),
    ("cull_face", lambda c: c.cull_face(sp.CCW), "mode"),
    ("front_face", lambda c: c.front_face(sp.FRONT), "mode"),
    ("matrix_mode", lambda c: c.matrix_mode(BAD_ENUM), "mode"),
    ("get_matrix", lambda c: c.get_matrix(BAD_ENUM), "mode"),
    ("light-light", lambda c: c.light(BAD_ENUM, sp.DIFFUSE, (1, 1, 1, 1)), "light"),
    ("light-LIGHT8", lambda c: c.light(sp.LIGHT0 + 8, sp.DIFFUSE, (1, 1, 1, 1)), "light"),
    ("light-pname", lambda c: c.light(sp.LIGHT0, BAD_ENUM, (1, 1, 1, 1)), "pname"),
    ("light-pname-EMISSION", lambda c: c.light(sp.LIGHT0, sp.EMISSION, (1, 1, 1, 1)), "pname"),
    ("light_model", lambda c: c.light_model(sp.AMBIENT, (1, 1, 1, 1)), "pname"),
    ("material-face", lambda c: c.material(BAD_ENUM, sp.DIFFUSE, (1, 1, 1, 1)), "face"),
    ("material-face-CW", lambda c: c.material(sp.CW, sp.DIFFUSE, (1, 1, 1, 1)), "face"),
    ("material-pname", lambda c: c.material(sp.FRONT, BAD_ENUM, (1, 1, 1, 1)), "pname"),
    ("material-pname-POSITION",
     lambda c: c.material(sp.FRONT, sp.POSITION, (1, 1, 1, 1)), "pname"),
]


@pytest.mark.parametrize("call, parameter", [case[1:] for case in ENUM_CALLS],
                         ids=[case[0] for case in ENUM_CALLS])
def test_unknown_enums_raise_value_error_naming_the_parameter(ctx, call, parameter):
    with pytest.raises(ValueError, match=names(parameter)):
        call(ctx)


NON_INTEGER_ENUMS = [
    ("enable-float", lambda c: c.enable(float(sp.DEPTH_TEST)), "cap"),
    ("enable-bool", lambda c: c.enable(True), "cap"),
    ("enable-str", lambda c: c.enable("DEPTH_TEST"), "cap"),
    ("depth_func-None", lambda c: c.depth_func(None), "func"),
    ("stencil_op-float", lambda c: c.stencil_op(sp.KEEP, float(sp.KEEP), sp.KEEP), "dpfail"),
    ("blend_func_separate-str",
     lambda c: c.blend_func_separate(sp.ONE, sp.ZERO, "ONE", sp.ZERO), "src_alpha"),
    ("cull_face-str", lambda c: c.cull_face("BACK"), "mode"),
    ("light-float", lambda c: c.light(float(sp.LIGHT0), sp.DIFFUSE, (1, 1, 1, 1)), "light"),
]


@pytest.mark.parametrize("call, parameter", [case[1:] for case in NON_INTEGER_ENUMS],
                         ids=[case[0] for case in NON_INTEGER_ENUMS])
def test_non_integer_enums_raise_type_error_naming_the_parameter(ctx, call, parameter):
    with pytest.raises(TypeError, match=names(parameter)):
        call(ctx)


def test_a_refused_enum_leaves_the_state_unchanged(ctx):
    ctx.depth_func(sp.GREATER)
    with pytest.raises(ValueError):
        ctx.depth_func(BAD_ENUM)
    assert ctx.ops.depth_func == sp.GREATER
    with pytest.raises(ValueError):
        ctx.enable(BAD_ENUM)
    assert not ctx.is_enabled(sp.DEPTH_TEST)


def test_valid_enums_are_accepted(ctx):
    """Every value of each enum list is accepted (so the refusals above are about the
    value, not about the call)."""
    for func in sp.COMPARE_FUNCS:
        ctx.depth_func(func)
        ctx.stencil_func(func, 0, 0xFF)
    for op in sp.STENCIL_OPS:
        ctx.stencil_op(op, op, op)
    for factor in sp.BLEND_FACTORS:
        ctx.blend_func(factor, factor)
        ctx.blend_func_separate(factor, factor, factor, factor)
    for light in range(sp.LIGHT0, sp.LIGHT0 + 8):
        ctx.enable(light)
        ctx.light(light, sp.SPOT_CUTOFF, 45.0)
    ctx.enable(np.int64(sp.DEPTH_TEST))                           # NumPy integers too
    assert ctx.is_enabled(sp.DEPTH_TEST)


# ======================================================================================
# Other arguments of the Context
# ======================================================================================

BAD_ARGUMENTS = [
    # (id, call(ctx), exception, pattern)
    ("stencil_func-ref-float", lambda c: c.stencil_func(sp.ALWAYS, 1.5, 0xFF), TypeError,
     names("ref")),
    ("stencil_func-mask-None", lambda c: c.stencil_func(sp.ALWAYS, 1, None), TypeError,
     names("mask")),
    ("stencil_mask-float", lambda c: c.stencil_mask(255.0), TypeError, names("mask")),
    ("clear_stencil-float", lambda c: c.clear_stencil(0.5), TypeError, names("s")),
    ("clear-unknown-bits", lambda c: c.clear(sp.COLOR_BUFFER_BIT | 0x1), ValueError,
     names("mask")),
    ("clear-float", lambda c: c.clear(float(sp.COLOR_BUFFER_BIT)), TypeError, names("mask")),
    ("clear_depth-nan", lambda c: c.clear_depth(NAN), ValueError, names("depth")),
    ("clear_depth-str", lambda c: c.clear_depth("1"), TypeError, names("depth")),
    ("clear_color-nan", lambda c: c.clear_color(0, NAN, 0, 0), ValueError,
     r"clear_color|green"),
    ("clear_color-inf", lambda c: c.clear_color(0, 0, 0, INF), ValueError,
     r"clear_color|alpha"),
    ("color-nan", lambda c: c.color(NAN, 0, 0), ValueError, r"\bcolor\b|red"),
    ("color_ub-256", lambda c: c.color_ub(0, 256, 0), ValueError, r"color_ub|green"),
    ("color_ub-negative", lambda c: c.color_ub(0, 0, -1), ValueError, r"color_ub|blue"),
    ("color_ub-float", lambda c: c.color_ub(0.5, 0, 0), TypeError, names("red")),
    ("blend_color-nan", lambda c: c.blend_color(0, 0, NAN, 0), ValueError,
     r"blend_color|blue"),
    ("color_mask-str", lambda c: c.color_mask(True, "no", True, True), TypeError,
     names("green")),
    ("color_mask-None", lambda c: c.color_mask(True, True, True, None), TypeError,
     names("alpha")),
    ("depth_mask-None", lambda c: c.depth_mask(None), TypeError, names("flag")),
    ("depth_range-nan", lambda c: c.depth_range(NAN, 1.0), ValueError, names("near")),
    ("depth_range-inf", lambda c: c.depth_range(0.0, INF), ValueError, names("far")),
    ("scissor-negative-width", lambda c: c.scissor(0, 0, -1, 4), ValueError, names("width")),
    ("scissor-negative-height", lambda c: c.scissor(0, 0, 4, -2), ValueError,
     names("height")),
    ("scissor-float", lambda c: c.scissor(0.5, 0, 4, 4), TypeError, names("x")),
    ("polygon_offset-nan", lambda c: c.polygon_offset(NAN, 0.0), ValueError, names("factor")),
    ("polygon_offset-inf", lambda c: c.polygon_offset(1.0, -INF), ValueError, names("units")),
    ("light-value-length", lambda c: c.light(sp.LIGHT0, sp.DIFFUSE, (1, 1, 1)), ValueError,
     names("value")),
    ("light-value-nan", lambda c: c.light(sp.LIGHT0, sp.POSITION, (0, 0, NAN, 1)), ValueError,
     names("value")),
    ("light-spot_direction-4", lambda c: c.light(sp.LIGHT0, sp.SPOT_DIRECTION, (0, 0, -1, 0)),
     ValueError, names("value")),
    ("light-cutoff-95", lambda c: c.light(sp.LIGHT0, sp.SPOT_CUTOFF, 95.0), ValueError,
     names("value")),
    ("light-exponent-129", lambda c: c.light(sp.LIGHT0, sp.SPOT_EXPONENT, 129.0), ValueError,
     names("value")),
    ("light-attenuation-negative",
     lambda c: c.light(sp.LIGHT0, sp.LINEAR_ATTENUATION, -0.5), ValueError, names("value")),
    ("light-scalar-vector", lambda c: c.light(sp.LIGHT0, sp.SPOT_CUTOFF, (45.0,)), TypeError,
     names("value")),
    ("light_model-nan", lambda c: c.light_model(sp.LIGHT_MODEL_AMBIENT, (NAN, 0, 0, 1)),
     ValueError, names("value")),
    ("material-shininess-200", lambda c: c.material(sp.FRONT, sp.SHININESS, 200.0),
     ValueError, names("value")),
    ("material-value-inf", lambda c: c.material(sp.FRONT, sp.SPECULAR, (1, 1, INF, 1)),
     ValueError, names("value")),
    ("material-value-length", lambda c: c.material(sp.FRONT, sp.EMISSION, (1, 1, 1)),
     ValueError, names("value")),
]


@pytest.mark.parametrize("call, error, pattern", [case[1:] for case in BAD_ARGUMENTS],
                         ids=[case[0] for case in BAD_ARGUMENTS])
def test_bad_arguments_are_refused_naming_the_parameter(ctx, call, error, pattern):
    with pytest.raises(error, match=pattern):
        call(ctx)


@pytest.mark.parametrize("width, height, parameter", [
    (0, 8, "width"), (8, 0, "height"), (-4, 8, "width"), (8, -1, "height"),
    (20000, 8, "width"), (8, 20000, "height"),
])
def test_zero_negative_or_huge_context_size(width, height, parameter):
    with pytest.raises(ValueError, match=names(parameter)):
        sp.Context(width, height)


def test_context_arguments_of_the_wrong_type():
    with pytest.raises(TypeError, match=names("width")):
        sp.Context(8.0, 8)
    with pytest.raises(TypeError, match=names("height")):
        sp.Context(8, "8")
    with pytest.raises(TypeError, match=names("hdr")):
        sp.Context(8, 8, hdr="yes")


@pytest.mark.parametrize("args, error, parameter", [
    ((0, 0, 0, 8), ValueError, "width"),
    ((0, 0, 8, 0), ValueError, "height"),
    ((0, 0, -8, 8), ValueError, "width"),
    ((0, 0, 8, -1), ValueError, "height"),
    ((0, 0, 20000, 8), ValueError, "width"),
    ((0.0, 0, 8, 8), TypeError, "x"),
    ((0, None, 8, 8), TypeError, "y"),
    ((0, 0, 8.0, 8), TypeError, "width"),
    ((10**6, 0, 8, 8), ValueError, "x"),
])
def test_bad_viewport(ctx, args, error, parameter):
    with pytest.raises(error, match=names(parameter)):
        ctx.viewport(*args)
    assert ctx.raster.viewport == (0, 0, 8, 8)                    # unchanged


# ======================================================================================
# Matrices
# ======================================================================================

@pytest.mark.parametrize("mode", [sp.MODELVIEW, sp.PROJECTION], ids=["MODELVIEW", "PROJECTION"])
def test_matrix_stack_underflow_and_overflow(ctx, mode):
    ctx.matrix_mode(mode)
    with pytest.raises(ValueError, match="pop_matrix.*underflow"):
        ctx.pop_matrix()
    for _ in range(31):                                           # 32 matrices in all
        ctx.push_matrix()
    ctx.translate(1.0, 2.0, 3.0)
    with pytest.raises(ValueError, match="push_matrix.*overflow"):
        ctx.push_matrix()
    np.testing.assert_array_equal(ctx.get_matrix()[:3, 3], [1.0, 2.0, 3.0])  # top intact
    for _ in range(31):
        ctx.pop_matrix()
    np.testing.assert_array_equal(ctx.get_matrix(), np.eye(4))
    with pytest.raises(ValueError, match="pop_matrix.*underflow"):
        ctx.pop_matrix()


NON_FINITE_MATRIX_CALLS = [
    # (id, call(ctx), pattern naming the offending parameter)
    ("translate-x", lambda c: c.translate(NAN, 0, 0), names("x")),
    ("translate-y", lambda c: c.translate(0, INF, 0), names("y")),
    ("translate-z", lambda c: c.translate(0, 0, -INF), names("z")),
    ("scale-x", lambda c: c.scale(NAN, 1, 1), names("x")),
    ("scale-z", lambda c: c.scale(1, 1, INF), names("z")),
    ("rotate-angle", lambda c: c.rotate(NAN, 0, 0, 1), names("angle_degrees")),
    ("rotate-angle-inf", lambda c: c.rotate(INF, 0, 0, 1), names("angle_degrees")),
    ("rotate-axis-y", lambda c: c.rotate(30, 0, NAN, 1), names("y")),
    ("perspective-fovy", lambda c: c.perspective(NAN, 1, 0.1, 10), names("fovy_degrees")),
    ("perspective-aspect", lambda c: c.perspective(60, INF, 0.1, 10), names("aspect")),
    ("perspective-near", lambda c: c.perspective(60, 1, NAN, 10), names("near")),
    ("perspective-far", lambda c: c.perspective(60, 1, 0.1, INF), names("far")),
    ("frustum-left", lambda c: c.frustum(NAN, 1, -1, 1, 1, 10), names("left")),
    ("frustum-top", lambda c: c.frustum(-1, 1, -1, INF, 1, 10), names("top")),
    ("frustum-far", lambda c: c.frustum(-1, 1, -1, 1, 1, NAN), names("far")),
    ("ortho-right", lambda c: c.ortho(-1, INF, -1, 1, -1, 1), names("right")),
    ("ortho-bottom", lambda c: c.ortho(-1, 1, NAN, 1, -1, 1), names("bottom")),
    ("ortho-near", lambda c: c.ortho(-1, 1, -1, 1, -INF, 1), names("near")),
    ("look_at-eye", lambda c: c.look_at((0, NAN, 5), (0, 0, 0), (0, 1, 0)), names("eye")),
    ("look_at-center", lambda c: c.look_at((0, 0, 5), (INF, 0, 0), (0, 1, 0)), names("center")),
    ("look_at-up", lambda c: c.look_at((0, 0, 5), (0, 0, 0), (0, NAN, 0)), names("up")),
    ("load_matrix-nan", lambda c: c.load_matrix(np.full((4, 4), NAN)), r"^m\b"),
    ("mult_matrix-inf", lambda c: c.mult_matrix([INF] + [0.0] * 15), r"^m\b"),
]


@pytest.mark.parametrize("call, pattern", [case[1:] for case in NON_FINITE_MATRIX_CALLS],
                         ids=[case[0] for case in NON_FINITE_MATRIX_CALLS])
def test_non_finite_matrix_arguments_name_the_parameter(ctx, call, pattern):
    before = ctx.get_matrix()
    with pytest.raises(ValueError, match=pattern):
        call(ctx)
    np.testing.assert_array_equal(ctx.get_matrix(), before)       # nothing multiplied in


INVALID_MATRIX_CALLS = [
    # (id, call(ctx), exception, pattern)
    ("rotate-zero-axis", lambda c: c.rotate(30, 0, 0, 0), ValueError, names("axis")),
    ("rotate-str-angle", lambda c: c.rotate("30", 0, 0, 1), TypeError, names("angle_degrees")),
    ("perspective-fovy-180", lambda c: c.perspective(180, 1, 0.1, 10), ValueError,
     names("fovy_degrees")),
    ("perspective-fovy-0", lambda c: c.perspective(0, 1, 0.1, 10), ValueError,
     names("fovy_degrees")),
    ("perspective-aspect-0", lambda c: c.perspective(60, 0, 0.1, 10), ValueError,
     names("aspect")),
    ("perspective-near-negative", lambda c: c.perspective(60, 1, -0.1, 10), ValueError,
     names("near")),
    ("perspective-far-0", lambda c: c.perspective(60, 1, 0.1, 0), ValueError, names("far")),
    ("perspective-near-equals-far", lambda c: c.perspective(60, 1, 2, 2), ValueError,
     names("near")),
    ("frustum-near-0", lambda c: c.frustum(-1, 1, -1, 1, 0, 10), ValueError, names("near")),
    ("frustum-left-equals-right", lambda c: c.frustum(1, 1, -1, 1, 1, 10), ValueError,
     names("left")),
    ("ortho-bottom-equals-top", lambda c: c.ortho(-1, 1, 2, 2, -1, 1), ValueError,
     names("bottom")),
    ("look_at-eye-is-center", lambda c: c.look_at((1, 2, 3), (1, 2, 3), (0, 1, 0)),
     ValueError, names("center")),
    ("look_at-up-parallel", lambda c: c.look_at((0, 0, 5), (0, 0, 0), (0, 0, 2)), ValueError,
     names("up")),
    ("look_at-eye-length", lambda c: c.look_at((0, 5), (0, 0, 0), (0, 1, 0)), ValueError,
     names("eye")),
    ("mult_matrix-3x3", lambda c: c.mult_matrix(np.eye(3)), ValueError, r"^m\b"),
    ("mult_matrix-15", lambda c: c.mult_matrix(np.zeros(15)), ValueError, r"^m\b"),
    ("mult_matrix-4x4x1", lambda c: c.mult_matrix(np.zeros((4, 4, 1))), ValueError, r"^m\b"),
    ("mult_matrix-str", lambda c: c.mult_matrix("identity"), TypeError, r"^m\b"),
    ("load_matrix-2x8", lambda c: c.load_matrix(np.zeros((2, 8))), ValueError, r"^m\b"),
    ("load_matrix-None", lambda c: c.load_matrix(None), (TypeError, ValueError), r"^m\b"),
]


@pytest.mark.parametrize("call, error, pattern", [case[1:] for case in INVALID_MATRIX_CALLS],
                         ids=[case[0] for case in INVALID_MATRIX_CALLS])
def test_invalid_matrix_arguments_name_the_parameter(ctx, call, error, pattern):
    before = ctx.get_matrix()
    with pytest.raises(error, match=pattern):
        call(ctx)
    np.testing.assert_array_equal(ctx.get_matrix(), before)


@pytest.mark.parametrize("call, pattern", [
    (lambda c: c.polygon_offset(10**400, 0.0), names("factor")),
    (lambda c: c.translate(10**400, 0, 0), names("x")),
    (lambda c: c.color(10**400, 0, 0), r"\bcolor\b|red"),
], ids=["polygon_offset", "translate", "color"])
def test_integers_too_large_for_a_float_are_a_value_error(ctx, call, pattern):
    """A Python int beyond float64 (10**400) is as unusable as inf: the contract says
    ValueError naming the parameter, not NumPy's OverflowError."""
    with pytest.raises(ValueError, match=pattern):
        call(ctx)


def test_huge_scissor_box_is_refused_or_harmless():
    """glScissor takes any GLint; softpipe must not pass a Python int beyond int64 on to
    the setup stage (OverflowError there). Either refuse it naming the parameter or
    clip it like any box outside the framebuffer."""
    ctx = sp.Context(8, 8)
    mesh = sp.Mesh(np.array([[-1, -1, 0], [3, -1, 0], [-1, 3, 0]], dtype=float), TRIANGLES)
    try:
        ctx.scissor(2**70, 0, 4, 4)
    except ValueError as error:
        assert re.search(names("x"), str(error)), str(error)
        return
    ctx.enable(sp.SCISSOR_TEST)
    ctx.draw(mesh)                                                # the box covers no pixel
    assert np.all(ctx.read_pixels() == 0)


# ======================================================================================
# Programs
# ======================================================================================

@sp.fragment_program(varyings={"color": 4}, uniforms=("tint",))
def tinted(color, tint):
    """Module level, so that it is importable by name like a real program."""
    return color[0] * tint, color[1] * tint, color[2] * tint, color[3]


@sp.fragment_program(varyings={"uv": 2}, textures=("image",))
def sampled(uv, image):
    return texture_2d_lod(image, uv[0], uv[1], 0.0)


def passthrough(attributes, uniforms):
    n = len(attributes["position"])
    return sp.VertexOutput(attributes["position"], {"color": np.ones((n, 4)),
                                                    "uv": np.zeros((n, 2))})


def vertex_returning(position=None, varyings=None):
    def program(attributes, uniforms):
        n = len(attributes["position"])
        return sp.VertexOutput(attributes["position"] if position is None else position(n),
                               {"color": np.ones((n, 4))} if varyings is None else varyings(n))
    return program


def test_draw_with_a_program_that_is_not_a_program(ctx):
    for program in (tinted, passthrough, "fixed", (passthrough, tinted)):
        with pytest.raises(TypeError, match=names("program")):
            ctx.draw(triangle(), program=program)


def test_program_parts_are_checked():
    with pytest.raises(TypeError, match=names("vertex")):
        sp.Program("not callable", tinted)
    with pytest.raises(TypeError, match=names("fragment")):
        sp.Program(passthrough, lambda color: (0, 0, 0, 1))


def test_fragment_program_declarations_are_checked():
    with pytest.raises(ValueError, match="parameters"):
        @sp.fragment_program(varyings={"color": 4}, uniforms=("tint",))
        def swapped(tint, color):
            return 0.0, 0.0, 0.0, 1.0
    with pytest.raises(ValueError, match=re.escape("varyings['color']")):
        @sp.fragment_program(varyings={"color": 0})
        def empty(color):
            return 0.0, 0.0, 0.0, 1.0
    with pytest.raises(ValueError, match=re.escape("varyings['color']")):
        @sp.fragment_program(varyings={"color": 17})
        def wide(color):
            return 0.0, 0.0, 0.0, 1.0
    for shape in ((0,), [3], (3.0,), 3):
        with pytest.raises(ValueError, match=re.escape("uniforms['tint']")):
            @sp.fragment_program(varyings={"color": 4}, uniforms={"tint": shape})
            def shaped(color, tint):
                return 0.0, 0.0, 0.0, 1.0


@pytest.mark.parametrize("position, pattern", [
    (lambda n: np.full((n, 4), NAN), "vertex program"),
    (lambda n: np.array([[0, 0, 0, 1]] * (n - 1) + [[0, 0, INF, 1]], dtype=float),
     "vertex program"),
    (lambda n: np.zeros((n, 3)), "position"),
    (lambda n: np.zeros((n + 1, 4)), "position"),
    (lambda n: np.zeros(4 * n), "position"),
], ids=["nan", "inf-z", "Nx3", "N+1 rows", "flat"])
def test_vertex_program_bad_clip_positions(ctx, position, pattern):
    program = sp.Program(vertex_returning(position=position), tinted)
    with pytest.raises(ValueError, match=pattern):
        ctx.draw(triangle(), program=program, uniforms={"tint": 1.0})


@pytest.mark.parametrize("varyings, pattern", [
    (lambda n: {}, "color"),                                      # missing varying
    (lambda n: {"color": np.ones((n, 3))}, "color"),              # wrong width
    (lambda n: {"color": np.full((n, 4), NAN)}, "vertex program"),
], ids=["missing", "width", "nan"])
def test_vertex_program_bad_varyings(ctx, varyings, pattern):
    program = sp.Program(vertex_returning(varyings=varyings), tinted)
    with pytest.raises(ValueError, match=pattern):
        ctx.draw(triangle(), program=program, uniforms={"tint": 1.0})


def test_vertex_program_returning_something_else(ctx):
    program = sp.Program(lambda attributes, uniforms: attributes["position"], tinted)
    with pytest.raises(TypeError, match="vertex program"):
        ctx.draw(triangle(), program=program, uniforms={"tint": 1.0})


def test_fragment_program_uniforms_must_be_given(ctx):
    program = sp.Program(passthrough, tinted)
    with pytest.raises(ValueError, match=r"uniforms.*'tint'"):
        ctx.draw(triangle(), program=program)
    with pytest.raises(ValueError, match=r"uniforms.*'tint'"):
        ctx.draw(triangle(), program=program, uniforms={"tin": 1.0})
    with pytest.raises(ValueError, match=re.escape("uniforms['tint']")):
        ctx.draw(triangle(), program=program, uniforms={"tint": NAN})
    with pytest.raises(ValueError, match=re.escape("uniforms['tint']")):
        ctx.draw(triangle(), program=program, uniforms={"tint": np.array([1.0, INF])})
    with pytest.raises(TypeError, match=re.escape("uniforms['tint']")):
        ctx.draw(triangle(), program=program, uniforms={"tint": "bright"})
    with pytest.raises(TypeError, match=names("uniforms")):
        ctx.draw(triangle(), program=program, uniforms=[("tint", 1.0)])
    ctx.draw(triangle(), program=program, uniforms={"tint": 0.5})   # and with it, it draws
    assert tuple(ctx.read_pixels()[4, 4]) == (128, 128, 128, 255)


@sp.fragment_program(varyings={"color": 4}, uniforms={"gain": (), "rgb": (3,)})
def tinted_rgb(color, gain, rgb):
    """Indexes rgb[2]: compiled code reads it unchecked, so its shape is declared."""
    return color[0] * rgb[0] * gain, color[1] * rgb[1] * gain, color[2] * rgb[2] * gain, 1.0


@pytest.mark.parametrize("uniforms, name", [
    ({"gain": 1.0, "rgb": np.ones(2)}, "rgb"),                  # would read rgb[2] past it
    ({"gain": 1.0, "rgb": np.ones((3, 1))}, "rgb"),
    ({"gain": 1.0, "rgb": 0.5}, "rgb"),
    ({"gain": np.ones(3), "rgb": np.ones(3)}, "gain"),
], ids=["short", "2d", "scalar", "array for a scalar"])
def test_declared_uniform_shapes_are_enforced_before_drawing(ctx, uniforms, name):
    """A vertex program that checks nothing (as a user's may be) cannot let a uniform of
    another shape reach the loop: draw refuses it, naming it, and draws nothing."""
    program = sp.Program(passthrough, tinted_rgb)
    with pytest.raises(ValueError, match=re.escape(f"uniforms['{name}']")):
        ctx.draw(triangle(), program=program, uniforms=uniforms)
    assert np.all(ctx.read_pixels() == 0)
    ctx.draw(triangle(), program=program, uniforms={"gain": 1.0, "rgb": (0.5, 0.5, 0.5)})
    assert tuple(ctx.read_pixels()[4, 4]) == (128, 128, 128, 255)


def test_fragment_program_textures_must_be_given(ctx):
    program = sp.Program(passthrough, sampled)
    with pytest.raises(ValueError, match=r"textures.*'image'"):
        ctx.draw(triangle(), program=program)
    with pytest.raises(TypeError, match=re.escape("textures['image']")):  # raw texels
        ctx.draw(triangle(), program=program, textures={"image": np.zeros((2, 2, 4))})
    ctx.draw(triangle(), program=program, textures={"image": Texture2D(np.ones((2, 2)))})
    with pytest.raises(TypeError, match=names("textures")):
        ctx.draw(triangle(), program=program, textures=[np.zeros((2, 2, 4))])
