"""The GL twin: same API as softpipe.Context, GL's clears, draws and read-back."""

from __future__ import annotations

import inspect
import re
import threading

import numpy as np
import pytest

import softpipe as sp
from softpipe.gl import GLContext, GLSLProgram, GLUnavailableError, available
from softpipe.gl import shared as shared_module
from softpipe.textures import CubeMap
from tests.conftest import ALL_BUFFERS, FULL_SCREEN, quad

from .twin_helpers import both


def test_same_public_methods_and_signatures():
    public = [name for name, member in inspect.getmembers(sp.Context)
              if not name.startswith("_") and callable(member)]
    assert {"clear", "draw", "read_stencil", "stencil_op", "look_at"} <= set(public)
    for name in public:
        ours = inspect.signature(getattr(GLContext, name)).parameters
        theirs = inspect.signature(getattr(sp.Context, name)).parameters
        assert [(p.name, p.kind, p.default) for p in ours.values()] == \
               [(p.name, p.kind, p.default) for p in theirs.values()], name


def test_available_and_unavailable(monkeypatch):
    assert available()
    monkeypatch.setattr(shared_module, "_shared", None)
    monkeypatch.setattr(shared_module, "_failure", "no EGL display (test)")
    assert not available()
    with pytest.raises(GLUnavailableError, match="no EGL display"):
        GLContext(4, 4)


def test_new_framebuffer_starts_as_softpipe_s():
    ref, twin = both(5, 3)
    assert np.array_equal(twin.read_pixels(), ref.read_pixels())
    assert np.array_equal(twin.read_depth(), ref.read_depth())
    assert np.array_equal(twin.read_stencil(), ref.read_stencil())


def test_clear_reads_back():
    ref, twin = both(7, 5)                      # odd width: rows are not 4-byte aligned
    for ctx in (ref, twin):
        ctx.clear_color(0.2, 0.4, 0.6, 0.8)
        ctx.clear_depth(0.25)
        ctx.clear_stencil(0x107)                 # the low 8 bits are kept
        ctx.clear(ALL_BUFFERS)
    assert np.all(twin.read_pixels() == [51, 102, 153, 204])
    assert twin.read_pixels().shape == (5, 7, 4)
    assert np.all(twin.read_depth() == np.float32(0.25))
    assert np.all(twin.read_stencil() == 7)
    assert np.array_equal(twin.read_pixels(), ref.read_pixels())
    assert np.array_equal(twin.read_pixels_float(), ref.read_pixels_float())


def test_clear_honours_scissor_and_write_masks():
    ref, twin = both(16, 12)
    for ctx in (ref, twin):
        ctx.clear_color(1, 1, 1, 1)
        ctx.clear_stencil(0xFF)
        ctx.clear(ALL_BUFFERS)
        ctx.enable(sp.SCISSOR_TEST)
        ctx.scissor(2, 3, 5, 4)
        ctx.color_mask(True, False, True, False)
        ctx.stencil_mask(0x0F)
        ctx.depth_mask(False)
        ctx.clear_color(0, 0, 0, 0)
        ctx.clear_depth(0.0)
        ctx.clear_stencil(0)
        ctx.clear(ALL_BUFFERS)
    image = twin.read_pixels()
    assert list(image[12 - 1 - 3, 2]) == [0, 255, 0, 255]   # lower-left pixel of the box
    assert list(image[0, 0]) == [255, 255, 255, 255]
    assert twin.read_stencil()[12 - 1 - 3, 2] == 0xF0
    assert np.all(twin.read_depth() == 1.0)
    assert np.array_equal(image, ref.read_pixels())
    assert np.array_equal(twin.read_stencil(), ref.read_stencil())


def test_clear_rejects_unknown_bits():
    twin = GLContext(4, 4)
    with pytest.raises(ValueError, match="mask"):
        twin.clear(0x1)
    twin.clear(sp.COLOR_BUFFER_BIT)             # the error does not linger


def test_red_triangle_covers_the_lower_left_pixels():
    """Window y is up: the lower-left corner of the window is the last row of the image.
    The hypotenuse passes through the centres i + j = 31; they belong to no left or
    bottom edge, so they are not covered."""
    ref, twin = both(64, 64)
    triangle = sp.Mesh(np.array([[-1.0, -1, 0], [0, -1, 0], [-1, 0, 0]]), np.array([[0, 1, 2]]))
    for ctx in (ref, twin):
        ctx.color(1, 0, 0)
        ctx.draw(triangle)
    image = twin.read_pixels()
    j, i = np.mgrid[0:64, 0:64]                 # GL window row j (from the bottom), column i
    expected = (i + j <= 30)[::-1]
    assert np.array_equal(image[..., 0] == 255, expected)
    assert np.all(image[expected] == [255, 0, 0, 255])
    assert np.all(image[~expected] == 0)
    assert expected.sum() == 496 and list(image[63, 0]) == [255, 0, 0, 255]
    assert np.array_equal(image, ref.read_pixels())


def test_stencil_incr_twice_gives_two():
    twin = GLContext(8, 8)
    twin.enable(sp.STENCIL_TEST)
    twin.stencil_func(sp.ALWAYS, 0, 0xFF)
    twin.stencil_op(sp.KEEP, sp.KEEP, sp.INCR)
    left_half = quad(-1, -1, 0, 1)
    twin.draw(left_half)
    twin.draw(left_half)
    stencil = twin.read_stencil()
    assert np.all(stencil[:, :4] == 2) and np.all(stencil[:, 4:] == 0)
    twin.stencil_func(sp.EQUAL, 2, 0xFF)
    twin.stencil_op(sp.KEEP, sp.KEEP, sp.KEEP)
    twin.color(0, 1, 0)
    twin.draw(FULL_SCREEN)
    image = twin.read_pixels()
    assert np.all(image[:, :4] == [0, 255, 0, 255]) and np.all(image[:, 4:] == 0)


@pytest.mark.parametrize("op", sp.STENCIL_OPS, ids=lambda op: sp.NAMES[op])
@pytest.mark.parametrize("start", [0, 1, 254, 255])
def test_stencil_ops_match_softpipe(op, start):
    """Each op twice on depth pass, and on depth fail (sfail with a failing stencil)."""
    ref, twin = both(8, 4)
    for ctx in (ref, twin):
        ctx.clear_stencil(start)
        ctx.clear_depth(0.5)
        ctx.clear(ALL_BUFFERS)
        ctx.enable(sp.STENCIL_TEST)
        ctx.enable(sp.DEPTH_TEST)
        ctx.stencil_func(sp.ALWAYS, 0x5A, 0xFF)
        ctx.stencil_mask(0x7F)
        ctx.stencil_op(sp.KEEP, op, op)
        for _ in range(2):
            ctx.draw(quad(-1, -1, 0, 1, z=-0.5))        # passes the depth test
            ctx.draw(quad(0, -1, 1, 1, z=0.5))          # fails it
        ctx.stencil_func(sp.NEVER, 0x5A, 0xFF)
        ctx.stencil_op(op, sp.KEEP, sp.KEEP)
        ctx.draw(quad(-1, -1, 1, 0, z=-0.5))            # fails the stencil test
    assert np.array_equal(twin.read_stencil(), ref.read_stencil())


def test_depth_test_and_depth_mask():
    twin = GLContext(8, 8)
    twin.clear(ALL_BUFFERS)
    twin.enable(sp.DEPTH_TEST)
    twin.color(1, 0, 0)
    twin.draw(quad(-1, -1, 1, 1, z=-0.5))               # window depth 0.25
    twin.color(0, 0, 1)
    twin.draw(quad(-1, -1, 1, 1, z=0.5))                # behind: fails LESS
    assert np.all(twin.read_pixels() == [255, 0, 0, 255])
    assert np.all(twin.read_depth() == np.float32(0.25))
    twin.depth_func(sp.GREATER)
    twin.depth_mask(False)
    twin.draw(quad(-1, -1, 0, 1, z=0.5))                # passes GREATER, depth kept
    image = twin.read_pixels()
    assert np.all(image[:, :4] == [0, 0, 255, 255]) and np.all(image[:, 4:] == [255, 0, 0, 255])
    assert np.all(twin.read_depth() == np.float32(0.25))
    twin.disable(sp.DEPTH_TEST)                         # no test, and no depth write
    twin.depth_mask(True)
    twin.draw(quad(-1, -1, 1, 1, z=0.9))
    assert np.all(twin.read_depth() == np.float32(0.25))


def test_color_mask_prevents_the_write():
    twin = GLContext(4, 4)
    twin.color_mask(False, True, True, True)
    twin.draw(FULL_SCREEN)
    assert np.all(twin.read_pixels() == [0, 255, 255, 255])


def test_raw_state_survives_moderngl(gl_device):
    """moderngl's own state calls on the shared context change nothing a GLContext does:
    its state is set again before every clear and draw."""
    import moderngl  # installed, since gl_device exists

    ref, twin = both(16, 16)
    for ctx in (ref, twin):
        ctx.color_mask(True, True, False, True)
        ctx.enable(sp.STENCIL_TEST)
        ctx.stencil_op(sp.KEEP, sp.KEEP, sp.INCR)
    mgl = gl_device.ctx
    with gl_device.current():
        fbo = mgl.simple_framebuffer((4, 4))
        fbo.use()                                       # binds it, sets its masks and viewport
        mgl.enable(moderngl.BLEND | moderngl.CULL_FACE | moderngl.DEPTH_TEST)
        mgl.blend_func = moderngl.ONE, moderngl.ONE
        mgl.depth_func = ">"
        mgl.front_face = "cw"
        mgl.scissor = (0, 0, 1, 1)
        mgl.polygon_offset = (1.0, 1.0)
        fbo.clear(0.5, 0.5, 0.5, 0.5)
    for ctx in (ref, twin):
        ctx.color(1, 0.5, 1, 1)
        ctx.draw(quad(-0.5, -0.5, 0.5, 0.5, z=0.3))
    with gl_device.current():
        fbo.release()
    image = twin.read_pixels()
    assert list(image[8, 8]) == [255, 128, 0, 255]
    assert np.array_equal(image, ref.read_pixels())
    assert np.array_equal(twin.read_depth(), ref.read_depth())
    assert np.array_equal(twin.read_stencil(), ref.read_stencil())


def test_draws_while_another_gl_context_is_current(gl_device):
    """The twin makes its context current for each call and then restores the caller's."""
    import moderngl  # installed, since gl_device exists

    twin = GLContext(4, 4)
    other = moderngl.create_standalone_context(backend="egl")   # now current
    try:
        before = gl_device.egl.current()
        twin.color(0, 1, 0)
        twin.draw(FULL_SCREEN)
        assert np.all(twin.read_pixels() == [0, 255, 0, 255])
        assert gl_device.egl.current() == before
        assert other.buffer(b"abcd").read() == b"abcd"          # still usable
    finally:
        other.release()        # destroyed, but current until something else is made so
    twin.draw(FULL_SCREEN)     # which cannot be made current again: none is
    assert gl_device.egl.current()[3] is None


def test_usable_from_another_thread():
    twin = GLContext(4, 4)
    twin.color(1, 0, 0)
    worker = threading.Thread(target=twin.draw, args=(FULL_SCREEN,))
    worker.start()
    worker.join()
    assert np.all(twin.read_pixels() == [255, 0, 0, 255])


def test_two_contexts_keep_their_own_state_and_pixels():
    a, b = GLContext(4, 4), GLContext(6, 2)
    a.color(1, 0, 0)
    b.color(0, 0, 1)
    b.enable(sp.BLEND)
    b.blend_func(sp.ONE, sp.ONE)
    for _ in range(2):
        a.draw(FULL_SCREEN)
        b.draw(FULL_SCREEN)
    b.color(0, 1, 0)
    b.draw(FULL_SCREEN)
    assert np.all(a.read_pixels() == [255, 0, 0, 255])
    assert np.all(b.read_pixels() == [0, 255, 255, 255])


@pytest.mark.parametrize("factors", [
    (sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA, sp.ONE, sp.ZERO),
    (sp.DST_COLOR, sp.SRC_COLOR, sp.ONE_MINUS_DST_ALPHA, sp.DST_ALPHA),
    (sp.CONSTANT_COLOR, sp.ONE_MINUS_CONSTANT_ALPHA, sp.CONSTANT_ALPHA, sp.ONE),
    (sp.SRC_ALPHA_SATURATE, sp.ONE, sp.ONE, sp.ONE_MINUS_SRC_ALPHA),
])
def test_blending_matches_softpipe(factors):
    ref, twin = both(8, 8)
    for ctx in (ref, twin):
        ctx.clear_color(0.2, 0.5, 0.7, 0.4)
        ctx.clear(sp.COLOR_BUFFER_BIT)
        ctx.enable(sp.BLEND)
        ctx.blend_func_separate(*factors)
        ctx.blend_color(0.3, 0.6, 0.9, 0.25)
        ctx.color(0.9, 0.3, 0.1, 0.6)
        ctx.draw(quad(-1, -1, 0.5, 0.5))
    difference = np.abs(twin.read_pixels().astype(int) - ref.read_pixels())
    assert difference.max() <= 1


def test_culling_and_front_face_match_softpipe():
    clockwise = sp.Mesh(np.array([[-1.0, -1, 0], [-1, 1, 0], [1, -1, 0]]), np.array([[0, 1, 2]]))
    counter = quad(0, 0, 1, 1)
    ref, twin = both(8, 8)
    for ctx in (ref, twin):
        ctx.enable(sp.CULL_FACE)
        ctx.color(1, 0, 0)
        ctx.draw(clockwise)                              # culled
        ctx.draw(counter)
        ctx.front_face(sp.CW)
        ctx.color(0, 1, 0)
        ctx.draw(clockwise)                              # front now
        ctx.draw(counter)                                # culled
        ctx.scale(1, -1, 1)                              # mirrored: counter is clockwise
        ctx.color(0, 0, 1)
        ctx.draw(counter)
    image = twin.read_pixels()
    assert list(image[7, 0]) == [0, 255, 0, 255] and list(image[0, 7]) == [255, 0, 0, 255]
    assert list(image[7, 7]) == [0, 0, 255, 255]
    assert np.array_equal(image, ref.read_pixels())


def test_viewport_and_depth_range_match_softpipe():
    """Both interpolate window depth on the plane of the unsnapped vertices (coverage
    uses the snapped ones): both match the exact plane to float32 precision."""
    ref, twin = both(20, 10)
    for ctx in (ref, twin):
        ctx.clear(ALL_BUFFERS)
        ctx.enable(sp.DEPTH_TEST)
        ctx.viewport(3, 2, 12, 6)
        ctx.depth_range(0.2, 0.6)
        ctx.matrix_mode(sp.PROJECTION)
        ctx.perspective(50, 2, 1, 5)
        ctx.matrix_mode(sp.MODELVIEW)
        ctx.translate(0, 0, -3)
        ctx.rotate(30, 1, 1, 0)
        ctx.color(0.5, 0.25, 1)                         # 127.5: either rounding is fine
        ctx.draw(quad(-2, -1, 2, 1))
    image, expected = twin.read_pixels().astype(int), ref.read_pixels()
    covered = image[..., 3] > 0
    assert np.array_equal(covered, expected[..., 3] > 0)           # the same pixels
    assert 0 < covered.sum() < 6 * 12
    assert np.abs(image - expected).max() <= 1

    corners = np.array([[-2, -1, 0, 1], [2, -1, 0, 1], [2, 1, 0, 1], [-2, 1, 0, 1]], float)
    clip = corners @ (ref.get_matrix(sp.PROJECTION) @ ref.get_matrix(sp.MODELVIEW)).T
    ndc = clip[:, :3] / clip[:, 3:]
    window = np.c_[(ndc[:, 0] + 1) * 6 + 3, (ndc[:, 1] + 1) * 3 + 2, np.ones(4)]
    plane = np.linalg.lstsq(window, (0.4 * ndc[:, 2] + 0.8) / 2, rcond=None)[0]
    rows, columns = np.mgrid[9:-1:-1, 0:20] + 0.5                  # image rows, top first
    exact = plane[0] * columns + plane[1] * rows + plane[2]
    assert np.abs(twin.read_depth() - exact)[covered].max() < 2e-7
    assert np.abs(ref.read_depth() - exact)[covered].max() < 2e-7


def offset_depth(ctx, z: float) -> float:
    ctx.enable(sp.DEPTH_TEST)
    ctx.depth_func(sp.ALWAYS)
    ctx.enable(sp.POLYGON_OFFSET_FILL)
    ctx.polygon_offset(0.0, 3.0)
    ctx.draw(quad(-1, -1, 1, 1, z=z))
    depths = ctx.read_depth()
    assert np.all(depths == depths[0, 0])
    return float(depths[0, 0])


@pytest.mark.parametrize("z", [-0.99, -0.9, -0.4, 0.25, 0.9])
def test_polygon_offset_units_follow_the_float_depth_rule(z):
    """r of a float depth buffer is 2^(e - 23), e the exponent of the triangle's largest
    depth |z| = f 2^e, 1 <= f < 2 (GL 4.6 section 14.6.5)."""
    depth = float(np.float32((z + 1) / 2))
    exponent = int(np.frexp(depth)[1]) - 1
    assert offset_depth(sp.Context(4, 4), z) == np.float32(depth + 3 * 2.0 ** (exponent - 23))


@pytest.mark.parametrize("z", [-0.4, 0.25, 0.9])
def test_polygon_offset_matches_llvmpipe_for_depths_from_a_quarter_up(z):
    """Measured: llvmpipe's offset units agree with the spec rule for window depths
    0.3, 0.625, 0.95, but not below a quarter (2 r at depth 0.05, a negative offset at
    0.005): there softpipe keeps the spec's value."""
    ref, twin = both(4, 4)
    assert offset_depth(ref, z) == offset_depth(twin, z)


def test_vertex_colours_and_lighting_off_match_softpipe():
    colors = np.array([[1, 0, 0, 1], [0, 1, 0, 0.5], [0, 0, 1, 1], [1, 1, 1, 0]])
    ref, twin = both(32, 24)
    for ctx in (ref, twin):
        ctx.matrix_mode(sp.PROJECTION)
        ctx.frustum(-1, 1, -0.75, 0.75, 1, 10)
        ctx.matrix_mode(sp.MODELVIEW)
        ctx.look_at((0.5, 0.3, 2.5), (0, 0, 0), (0, 1, 0))
        ctx.draw(quad(-1, -1, 1, 1, colors=colors))
    difference = np.abs(twin.read_pixels().astype(int) - ref.read_pixels())
    assert difference.max() <= 1


def test_hdr_buffer_keeps_values_beyond_one():
    ref, twin = both(4, 4, hdr=True)
    for ctx in (ref, twin):
        ctx.clear_color(2.0, -1.0, 0.5, 1.0)
        ctx.clear(sp.COLOR_BUFFER_BIT)
        ctx.color(3.0, 0.25, -0.5, 1.0)
        ctx.draw(quad(-1, -1, 0, 1))
    values = twin.read_pixels_float()
    assert np.array_equal(values[:, 0], np.broadcast_to([3.0, 0.25, -0.5, 1.0], (4, 4)))
    assert np.array_equal(values[:, 3], np.broadcast_to([2.0, -1.0, 0.5, 1.0], (4, 4)))
    assert list(twin.read_pixels()[0, 3]) == [255, 0, 128, 255]
    assert twin.read_pixels().dtype == np.uint8
    assert np.array_equal(values, ref.read_pixels_float())


def test_hdr_read_pixels_matches_softpipe():
    ref, twin = both(2, 2, hdr=True)
    for ctx in (ref, twin):
        ctx.clear_color(2.0, -1.0, 0.5, 1.0)
        ctx.clear(sp.COLOR_BUFFER_BIT)
    assert np.array_equal(twin.read_pixels(), ref.read_pixels())
    assert ref.read_pixels().dtype == np.uint8


TINT_VERTEX = """#version 330 core
in vec4 position;
uniform mat4 modelViewProj;
void main() { gl_Position = modelViewProj * position; }
"""
NORMAL_VERTEX = """#version 330 core
in vec4 position;
in vec3 normal;
void main() { gl_Position = position + vec4(normal, 0.0); }
"""
TINT_FRAGMENT = """#version 330 core
uniform vec4 tint;
uniform float gain[2];
out vec4 frag_color;
void main() { frag_color = tint * gain[0] * gain[1]; }
"""


def test_glsl_program_with_uniforms_by_name():
    twin = GLContext(8, 8)
    program = GLSLProgram(TINT_VERTEX, TINT_FRAGMENT)
    twin.translate(1, 0, 0)
    twin.draw(FULL_SCREEN, program, uniforms={"tint": (0.2, 0.4, 1.0, 1.0), "gain": [2.0, 0.5]})
    image = twin.read_pixels()
    assert np.all(image[:, 4:] == [51, 102, 255, 255]) and np.all(image[:, :4] == 0)
    with pytest.raises(ValueError, match="needs 'tint'"):
        twin.draw(FULL_SCREEN, program, uniforms={"gain": [1.0, 1.0]})
    with pytest.raises(ValueError, match="'gain'"):
        twin.draw(FULL_SCREEN, program, uniforms={"tint": (1, 1, 1, 1), "gain": 1.0})
    with pytest.raises(TypeError, match="'tint'"):
        twin.draw(FULL_SCREEN, program, uniforms={"tint": "red", "gain": [1.0, 1.0]})
    reads_normals = GLSLProgram(NORMAL_VERTEX, TINT_FRAGMENT)
    with pytest.raises(ValueError, match="'normal'"):
        twin.draw({"positions": np.zeros((3, 3)), "triangles": [[0, 1, 2]]}, reads_normals,
                  uniforms={"tint": (1, 1, 1, 1), "gain": [1, 1]})


def test_uniform_array_shortened_by_the_driver_takes_every_value():
    """GL reports an array only up to its last used element (here 2 of 4)."""
    fragment = TINT_FRAGMENT.replace("gain[2]", "gain[4]")
    twin = GLContext(2, 2)
    twin.draw(FULL_SCREEN, GLSLProgram(TINT_VERTEX, fragment),
              uniforms={"tint": (1.0, 0.5, 0.25, 1.0), "gain": [0.5, 2.0, 7.0, 9.0]})
    assert np.all(twin.read_pixels() == [255, 128, 64, 255])


def test_draw_rejects_programs_without_glsl_and_bad_textures():
    twin = GLContext(4, 4)
    numba_only = sp.Program(sp.programs.FIXED_FUNCTION.vertex, sp.programs.FIXED_FUNCTION.fragment)
    with pytest.raises(TypeError, match="program: vertex_color has no GLSL half"):
        twin.draw(FULL_SCREEN, numba_only)
    with pytest.raises(TypeError, match="program: expected a softpipe.Program"):
        twin.draw(FULL_SCREEN, "C7E2f")
    sampler_fragment = """#version 330 core
uniform sampler2D env;
out vec4 frag_color;
void main() { frag_color = texture(env, vec2(0.5)); }
"""
    program = GLSLProgram(TINT_VERTEX, sampler_fragment)
    with pytest.raises(ValueError, match="textures.*'env'"):
        twin.draw(FULL_SCREEN, program)
    with pytest.raises(TypeError, match=re.escape("textures['env']")):     # raw texels
        twin.draw(FULL_SCREEN, program, textures={"env": np.zeros((2, 2, 4))})
    with pytest.raises(TypeError, match=re.escape("textures['env']")):     # not a cube map
        twin.draw(FULL_SCREEN, program, textures={"env": CubeMap(np.zeros((6, 2, 2)))})
    with pytest.raises(TypeError, match="vertex_source"):
        GLSLProgram(None, TINT_FRAGMENT)


def test_release_deletes_the_framebuffer():
    twin = GLContext(4, 4)
    twin.release()
    with pytest.raises(RuntimeError, match="OpenGL error"):
        twin.read_pixels()
