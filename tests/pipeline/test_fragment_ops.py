"""Per-fragment operations against an independent model of OpenGL's rules.

The model below is written from the OpenGL 2.1 specification, section 4.1 (scissor,
stencil test, depth test, blending) and 4.2.3 (glClear), vectorized over whole buffers
with NumPy; it shares no code with softpipe. Each test prepares a framebuffer through
the public API (clears, scissored clears, draws), reads it back, draws a full-screen
quad with some GL state, and compares what softpipe wrote with the model applied to the
prepared buffers.

All read-backs (``read_pixels``/``read_depth``/``read_stencil``) have the top row first;
the model works on those images, so a scissor box in GL's window coordinates (lower-left
origin) is converted with :func:`window_region`.

Tolerance: stencil, depth and unblended colours must match exactly. A blended colour is
stored as round-half-to-even(c * 255); softpipe interpolates the (constant) vertex colour
and may contract ``Cs*S + Cd*D`` into a fused multiply-add, which moves c by a few ulps.
So a blended byte must equal the model's, except where the model's unrounded c * 255 lies
within 1e-6 of a half-integer, where either neighbour is accepted (at most 1/255 off).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

import numpy as np
import pytest

import softpipe as sp
from tests.conftest import ALL_BUFFERS, FULL_SCREEN, quad

FUNC_NAMES = ("NEVER", "LESS", "LEQUAL", "GREATER", "GEQUAL", "EQUAL", "NOTEQUAL", "ALWAYS")
OP_NAMES = ("KEEP", "ZERO", "REPLACE", "INCR", "INCR_WRAP", "DECR", "DECR_WRAP", "INVERT")
FACTOR_NAMES = (
    "ZERO", "ONE", "SRC_COLOR", "ONE_MINUS_SRC_COLOR", "SRC_ALPHA", "ONE_MINUS_SRC_ALPHA",
    "DST_ALPHA", "ONE_MINUS_DST_ALPHA", "DST_COLOR", "ONE_MINUS_DST_COLOR",
    "SRC_ALPHA_SATURATE", "CONSTANT_COLOR", "ONE_MINUS_CONSTANT_COLOR", "CONSTANT_ALPHA",
    "ONE_MINUS_CONSTANT_ALPHA",
)
FUNCS = {name: getattr(sp, name) for name in FUNC_NAMES}
OPS = {name: getattr(sp, name) for name in OP_NAMES}
FACTORS = {name: getattr(sp, name) for name in FACTOR_NAMES}
NAME_OF_FUNC = {v: k for k, v in FUNCS.items()}
NAME_OF_OP = {v: k for k, v in OPS.items()}
NAME_OF_FACTOR = {v: k for k, v in FACTORS.items()}
MASKS = (0xFF, 0x0F, 0xA5, 0x00)


# ======================================================================================
# The model (GL 2.1 section 4.1), independent of softpipe
# ======================================================================================

def model_compare(func: int, left, right) -> np.ndarray:
    """``left FUNC right`` elementwise (glStencilFunc / glDepthFunc; fragment on the left)."""
    left, right = np.broadcast_arrays(np.asarray(left), np.asarray(right))
    name = NAME_OF_FUNC[func]
    if name == "NEVER":
        return np.zeros(left.shape, dtype=bool)
    if name == "ALWAYS":
        return np.ones(left.shape, dtype=bool)
    return {"LESS": np.less, "LEQUAL": np.less_equal, "GREATER": np.greater,
            "GEQUAL": np.greater_equal, "EQUAL": np.equal,
            "NOTEQUAL": np.not_equal}[name](left, right)


def model_stencil_op(op: int, stored: np.ndarray, ref: int, write_mask: int) -> np.ndarray:
    """glStencilOp's ``op`` on 8-bit ``stored`` values, written through the write mask."""
    s = stored.astype(np.int64)
    name = NAME_OF_OP[op]
    new = {
        "KEEP": s,
        "ZERO": np.zeros_like(s),
        "REPLACE": np.full_like(s, ref),
        "INCR": np.minimum(s + 1, 255),
        "INCR_WRAP": (s + 1) % 256,
        "DECR": np.maximum(s - 1, 0),
        "DECR_WRAP": (s - 1) % 256,
        "INVERT": 255 - s,
    }[name]
    write_mask &= 0xFF
    return ((s & (0xFF ^ write_mask)) | (new & write_mask)).astype(np.uint8)


@dataclass(frozen=True)
class FragmentState:
    """The GL state the model reads, with GL's defaults (GL 2.1 tables 6.20-6.21)."""

    stencil_test: bool = False
    stencil_func: int = sp.ALWAYS
    stencil_ref: int = 0
    stencil_value_mask: int = 0xFF
    sfail: int = sp.KEEP
    dpfail: int = sp.KEEP
    dppass: int = sp.KEEP
    stencil_write_mask: int = 0xFF
    depth_test: bool = False
    depth_func: int = sp.LESS
    depth_mask: bool = True

    def apply(self, ctx: sp.Context) -> None:
        """Set this state on ``ctx`` through the public API."""
        for cap, on in ((sp.STENCIL_TEST, self.stencil_test), (sp.DEPTH_TEST, self.depth_test)):
            (ctx.enable if on else ctx.disable)(cap)
        ctx.stencil_func(self.stencil_func, self.stencil_ref, self.stencil_value_mask)
        ctx.stencil_op(self.sfail, self.dpfail, self.dppass)
        ctx.stencil_mask(self.stencil_write_mask)
        ctx.depth_func(self.depth_func)
        ctx.depth_mask(self.depth_mask)

    def describe(self) -> str:
        return (f"stencil_test={self.stencil_test} func={NAME_OF_FUNC[self.stencil_func]} "
                f"ref={self.stencil_ref:#x} value_mask={self.stencil_value_mask:#x} "
                f"ops=({NAME_OF_OP[self.sfail]}, {NAME_OF_OP[self.dpfail]}, "
                f"{NAME_OF_OP[self.dppass]}) write_mask={self.stencil_write_mask:#x} "
                f"depth_test={self.depth_test} depth_func={NAME_OF_FUNC[self.depth_func]} "
                f"depth_mask={self.depth_mask}")


def model_fragment_tests(state: FragmentState, stencil: np.ndarray, depth: np.ndarray,
                         fragment_depth, covered=True):
    """Stencil test, then depth test, then the stencil update and depth write.

    Returns (passed, new_stencil, new_depth) for fragments at the ``covered`` pixels.
    """
    covered = np.broadcast_to(covered, stencil.shape)
    ref = min(max(state.stencil_ref, 0), 255)                      # clamped to [0, 2^s - 1]
    value_mask = state.stencil_value_mask & 0xFF
    if state.stencil_test:
        stencil_pass = model_compare(state.stencil_func, ref & value_mask,
                                     stencil.astype(np.int64) & value_mask)
    else:
        stencil_pass = np.ones(stencil.shape, dtype=bool)
    if state.depth_test:
        depth_pass = model_compare(state.depth_func, fragment_depth, depth)
    else:                                    # a disabled depth test always passes
        depth_pass = np.ones(depth.shape, dtype=bool)
    passed = covered & stencil_pass & depth_pass
    new_stencil = stencil
    if state.stencil_test:
        def op(o):
            return model_stencil_op(o, stencil, ref, state.stencil_write_mask)
        updated = np.where(~stencil_pass, op(state.sfail),
                           np.where(~depth_pass, op(state.dpfail), op(state.dppass)))
        new_stencil = np.where(covered, updated, stencil).astype(np.uint8)
    new_depth = depth
    if state.depth_test and state.depth_mask:
        new_depth = np.where(passed, np.asarray(fragment_depth, dtype=np.float32), depth)
    return passed, new_stencil, new_depth.astype(np.float32)


def model_blend_factor(factor: int, src: np.ndarray, dst: np.ndarray,
                       constant: np.ndarray) -> np.ndarray:
    """The (..., 4) factor of GL 2.1 table 4.2 for every channel (RGB and alpha rows)."""
    shape = np.broadcast_shapes(src.shape, dst.shape)
    src, dst = np.broadcast_to(src, shape), np.broadcast_to(dst, shape)
    constant = np.broadcast_to(constant, shape)
    src_a, dst_a, const_a = src[..., 3:4], dst[..., 3:4], constant[..., 3:4]
    name = NAME_OF_FACTOR[factor]
    if name == "SRC_ALPHA_SATURATE":
        f = np.minimum(src_a, 1.0 - dst_a)
        return np.concatenate([np.broadcast_to(f, shape[:-1] + (3,)),
                               np.ones(shape[:-1] + (1,))], axis=-1)
    value = {
        "ZERO": np.zeros(shape), "ONE": np.ones(shape),
        "SRC_COLOR": src, "ONE_MINUS_SRC_COLOR": 1.0 - src,
        "SRC_ALPHA": src_a, "ONE_MINUS_SRC_ALPHA": 1.0 - src_a,
        "DST_ALPHA": dst_a, "ONE_MINUS_DST_ALPHA": 1.0 - dst_a,
        "DST_COLOR": dst, "ONE_MINUS_DST_COLOR": 1.0 - dst,
        "CONSTANT_COLOR": constant, "ONE_MINUS_CONSTANT_COLOR": 1.0 - constant,
        "CONSTANT_ALPHA": const_a, "ONE_MINUS_CONSTANT_ALPHA": 1.0 - const_a,
    }[name]
    return np.broadcast_to(value, shape).astype(np.float64)


def model_blend(src, dst, src_rgb, dst_rgb, src_alpha, dst_alpha, constant=(0, 0, 0, 0)):
    """C = Cs S + Cd D (FUNC_ADD) with Cs clamped to [0, 1] first (fixed-point buffer),
    the result clamped to [0, 1]. Returns floats; store with :func:`model_unorm8`."""
    src = np.clip(np.asarray(src, dtype=np.float64), 0.0, 1.0)
    dst = np.asarray(dst, dtype=np.float64)
    constant = np.clip(np.asarray(constant, dtype=np.float64), 0.0, 1.0)

    def factors(rgb, alpha):
        f_rgb = model_blend_factor(rgb, src, dst, constant)
        f_alpha = model_blend_factor(alpha, src, dst, constant)
        return np.concatenate([f_rgb[..., :3], f_alpha[..., 3:]], axis=-1)

    result = src * factors(src_rgb, src_alpha) + dst * factors(dst_rgb, dst_alpha)
    return np.clip(result, 0.0, 1.0)


def model_unorm8(value) -> np.ndarray:
    """Float -> unorm8: clamp to [0, 1], scale by 255, round half to even."""
    return np.rint(np.clip(np.asarray(value, dtype=np.float64), 0.0, 1.0) * 255.0).astype(np.uint8)


def window_region(width: int, height: int, box) -> np.ndarray:
    """(H, W) bool image (top row first) of the pixels of a GL box (x, y, w, h)."""
    bx, by, bw, bh = box
    x = np.arange(width)[None, :]
    y = (height - 1 - np.arange(height))[:, None]                 # GL row of each image row
    return (bx <= x) & (x < bx + bw) & (by <= y) & (y < by + bh)


def model_clear(before: np.ndarray, value, region: np.ndarray, write=None) -> np.ndarray:
    """glClear of one buffer: ``value`` inside ``region``, through ``write`` (a per-channel
    bool mask for colour, a bit mask for stencil, a bool for depth)."""
    value = np.asarray(value, dtype=before.dtype)
    if before.ndim == 3:                                          # colour, per channel
        write = np.asarray((True,) * 4 if write is None else write, dtype=bool)
        return np.where(region[..., None] & write, value, before).astype(before.dtype)
    if before.dtype == np.uint8 and write is not None:            # stencil, per bit
        write &= 0xFF
        value = (before & (0xFF ^ write)) | (value & write)
    elif write is False:                                          # depth with depth_mask off
        return before.copy()
    return np.where(region, value, before).astype(before.dtype)


# ======================================================================================
# Scenes, through the public API
# ======================================================================================

def rect_mesh(rects, z=0.0, colors=None) -> sp.Mesh:
    """Quads (two CCW triangles each) over NDC rectangles (x0, y0, x1, y1); ``z`` is the
    NDC depth (a scalar, or 4 corner values in the order (x0,y0), (x1,y0), (x1,y1),
    (x0,y1)); ``colors`` gives one RGBA per quad (per-vertex colours)."""
    positions, triangles, vertex_colors = [], [], []
    zs = np.broadcast_to(np.asarray(z, dtype=np.float64), (4,))
    for i, (x0, y0, x1, y1) in enumerate(rects):
        positions += [[x0, y0, zs[0]], [x1, y0, zs[1]], [x1, y1, zs[2]], [x0, y1, zs[3]]]
        base = 4 * i
        triangles += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
        if colors is not None:
            vertex_colors += [colors[i]] * 4
    return sp.Mesh(np.array(positions), np.array(triangles),
                   colors=None if colors is None else np.array(vertex_colors, dtype=np.float64))


def pixel_rect(ctx, x, y, w, h):
    """NDC rectangle of the GL pixel box (x, y, w, h) with the default viewport."""
    return (2 * x / ctx.width - 1, 2 * y / ctx.height - 1,
            2 * (x + w) / ctx.width - 1, 2 * (y + h) / ctx.height - 1)


def scissored_clear(ctx, bits, box) -> None:
    ctx.enable(sp.SCISSOR_TEST)
    ctx.scissor(*box)
    ctx.clear(bits)
    ctx.disable(sp.SCISSOR_TEST)


def fill_depth(ctx, image: np.ndarray) -> None:
    """Give every pixel its own depth (``image`` top row first) by 1x1 scissored clears."""
    height = ctx.height
    ctx.enable(sp.SCISSOR_TEST)
    for row, col in np.ndindex(image.shape):
        ctx.scissor(col, height - 1 - row, 1, 1)
        ctx.clear_depth(float(image[row, col]))
        ctx.clear(sp.DEPTH_BUFFER_BIT)
    ctx.disable(sp.SCISSOR_TEST)


def snapshot(ctx):
    return ctx.read_stencil(), ctx.read_depth(), ctx.read_pixels()


QUAD_BYTES = (200, 100, 50, 230)
"""The quad's colour, set with color_ub: exactly representable, so no rounding question."""
CLEAR_BYTES = (10, 20, 30, 40)


def assert_buffers(ctx, stencil=None, depth=None, color=None, what=""):
    """Compare read-backs with expected images, listing a few differing pixels."""
    for name, expected, actual in (("stencil", stencil, ctx.read_stencil()),
                                   ("depth", depth, ctx.read_depth()),
                                   ("color", color, ctx.read_pixels())):
        if expected is None:
            continue
        expected = np.asarray(expected, dtype=actual.dtype)
        assert actual.shape == expected.shape, f"{name}: shape {actual.shape}"
        bad = actual != expected
        if bad.ndim == 3:
            bad = bad.any(axis=-1)
        if bad.any():
            rows, cols = np.nonzero(bad)
            samples = "; ".join(f"(row {r}, col {c}): expected {expected[r, c]}, got "
                                f"{actual[r, c]}" for r, c in zip(rows[:6], cols[:6], strict=True))
            pytest.fail(f"{name} differs at {bad.sum()} pixels with {what}: {samples}")


# ---- the stencil scene ----------------------------------------------------------------
STENCIL_SIZE = (32, 16)
"""Two 16x16 halves, each holding all 256 stencil values once: the left half's depth
makes the quad fail the depth test (LESS), the right half's makes it pass."""
FAIL_DEPTH, PASS_DEPTH, QUAD_DEPTH = 0.25, 0.75, 0.5


def stencil_pattern(width: int, height: int) -> np.ndarray:
    """value = (column mod 16) | (image row << 4), top row first."""
    return ((np.arange(width)[None, :] % 16) | (np.arange(height)[:, None] << 4)).astype(np.uint8)


def stencil_scene():
    """A context whose stencil holds every value in each half (see STENCIL_SIZE), built with
    write-masked scissored clears: the low nibble per column, the high nibble per row."""
    width, height = STENCIL_SIZE
    ctx = sp.Context(width, height)
    ctx.clear_color(*(np.array(CLEAR_BYTES) / 255.0))
    ctx.clear(sp.COLOR_BUFFER_BIT)
    ctx.clear_depth(FAIL_DEPTH)
    scissored_clear(ctx, sp.DEPTH_BUFFER_BIT, (0, 0, width // 2, height))
    ctx.clear_depth(PASS_DEPTH)
    scissored_clear(ctx, sp.DEPTH_BUFFER_BIT, (width // 2, 0, width - width // 2, height))
    ctx.stencil_mask(0x0F)
    for x in range(width):
        ctx.clear_stencil(x % 16)
        scissored_clear(ctx, sp.STENCIL_BUFFER_BIT, (x, 0, 1, height))
    ctx.stencil_mask(0xF0)
    for row in range(height):
        ctx.clear_stencil(row << 4)
        scissored_clear(ctx, sp.STENCIL_BUFFER_BIT, (0, height - 1 - row, width, 1))
    ctx.stencil_mask(0xFF)
    ctx.color_ub(*QUAD_BYTES)
    before = snapshot(ctx)
    np.testing.assert_array_equal(before[0], stencil_pattern(width, height),
                                  err_msg="preparing the stencil by masked clears failed")
    return ctx, before


def check_draw(ctx, before, state: FragmentState, fragment_depth, mesh=None):
    """Apply ``state``, draw ``mesh`` (the full quad) and compare with the model."""
    stencil, depth, color = before
    state.apply(ctx)
    ctx.draw(quad(z=2 * QUAD_DEPTH - 1) if mesh is None else mesh)
    passed, new_stencil, new_depth = model_fragment_tests(state, stencil, depth, fragment_depth)
    new_color = np.where(passed[..., None], np.array(QUAD_BYTES, dtype=np.uint8), color)
    assert_buffers(ctx, new_stencil, new_depth, new_color, what=state.describe())


# ======================================================================================
# The model itself (so that a mistake in it cannot hide one in softpipe)
# ======================================================================================

def test_model_stencil_ops_on_hand_values():
    stored = np.array([0, 1, 0x7F, 0xFE, 0xFF], dtype=np.uint8)
    expect = {
        "KEEP": [0, 1, 0x7F, 0xFE, 0xFF], "ZERO": [0, 0, 0, 0, 0],
        "REPLACE": [0x42] * 5, "INCR": [1, 2, 0x80, 0xFF, 0xFF],
        "INCR_WRAP": [1, 2, 0x80, 0xFF, 0], "DECR": [0, 0, 0x7E, 0xFD, 0xFE],
        "DECR_WRAP": [0xFF, 0, 0x7E, 0xFD, 0xFE], "INVERT": [0xFF, 0xFE, 0x80, 1, 0],
    }
    for name, values in expect.items():
        np.testing.assert_array_equal(model_stencil_op(OPS[name], stored, 0x42, 0xFF), values)
    # through a write mask: only the bits of 0x0F change
    np.testing.assert_array_equal(model_stencil_op(sp.INVERT, stored, 0, 0x0F),
                                  [0x0F, 0x0E, 0x70, 0xF1, 0xF0])


def test_model_blend_on_hand_values():
    src, dst = np.array([1.0, 0.5, 0.25, 0.5]), np.array([0.0, 0.5, 1.0, 0.25])
    np.testing.assert_allclose(model_blend(src, dst, sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA,
                                           sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA),
                               [0.5, 0.5, 0.625, 0.375])
    np.testing.assert_allclose(model_blend(src, dst, sp.SRC_ALPHA_SATURATE, sp.ZERO,
                                           sp.SRC_ALPHA_SATURATE, sp.ZERO),
                               [0.5, 0.25, 0.125, 0.5])
    np.testing.assert_allclose(model_blend([2.0, -1.0, 0.5, 1.5], dst, sp.ONE, sp.ONE,
                                           sp.ONE, sp.ONE), [1.0, 0.5, 1.0, 1.0])
    assert list(model_unorm8([0.5, 1.5 / 255, 2.5 / 255, -1.0, 2.0])) == [128, 2, 2, 0, 255]


# ======================================================================================
# Stencil
# ======================================================================================

OP_TRIPLES = [tuple(OP_NAMES[(i + k) % 8] for k in range(3)) for i in range(8)]
"""(sfail, dpfail, dppass): three different ops per draw; over the 8 triples every op
appears once as sfail, once as dpfail and once as dppass."""

STENCIL_CASES = ([(0x96, value_mask, write_mask) for value_mask in MASKS for write_mask in MASKS]
                 + [(0x00, 0xFF, 0xFF), (0xFF, 0xFF, 0xFF), (0x3C, 0x0F, 0xA5)])
"""(ref, value mask, write mask) drawn for every func and op triple."""


@pytest.mark.parametrize("ops", OP_TRIPLES, ids="-".join)
@pytest.mark.parametrize("func", FUNC_NAMES)
def test_stencil_func_and_ops_match_model(func, ops):
    """Every stored value against every func, each op as sfail, dpfail and dppass, with
    value and write masks; depth test on (dpfail and dppass) and off (dppass only)."""
    sfail, dpfail, dppass = (OPS[name] for name in ops)
    for (ref, value_mask, write_mask), depth_test in itertools.product(STENCIL_CASES,
                                                                        (True, False)):
        ctx, before = stencil_scene()
        state = FragmentState(stencil_test=True, stencil_func=FUNCS[func], stencil_ref=ref,
                              stencil_value_mask=value_mask, sfail=sfail, dpfail=dpfail,
                              dppass=dppass, stencil_write_mask=write_mask,
                              depth_test=depth_test)
        check_draw(ctx, before, state, np.float32(QUAD_DEPTH))


@pytest.mark.parametrize("func", FUNC_NAMES)
def test_stencil_ref_is_clamped_and_masks_keep_eight_bits(func):
    """glStencilFunc clamps ref to [0, 255]; the masks use their low 8 bits."""
    for ref, clamped in ((-7, 0), (300, 255), (2**40, 255)):
        ctx, before = stencil_scene()
        state = FragmentState(stencil_test=True, stencil_func=FUNCS[func], stencil_ref=clamped,
                              sfail=sp.INVERT, dpfail=sp.INCR, dppass=sp.REPLACE,
                              depth_test=True)
        state.apply(ctx)
        ctx.stencil_func(FUNCS[func], ref, 0x1FF)                 # low 8 bits: 0xFF
        ctx.stencil_mask(0xF00 | 0xFF)                            # low 8 bits: 0xFF
        ctx.draw(quad(z=2 * QUAD_DEPTH - 1))
        _, new_stencil, new_depth = model_fragment_tests(state, *before[:2],
                                                         np.float32(QUAD_DEPTH))
        assert_buffers(ctx, new_stencil, new_depth, what=f"stencil_func ref={ref}")


def test_stencil_test_runs_before_depth_test():
    """A fragment that fails the stencil test runs sfail (never dpfail) and writes no
    depth or colour, whether or not it would pass the depth test. Hand-computed."""
    ctx = sp.Context(4, 4)
    ctx.clear_color(*(np.array(CLEAR_BYTES) / 255.0))
    ctx.clear_stencil(0)
    ctx.clear_depth(1.0)
    ctx.clear(ALL_BUFFERS)
    ctx.clear_stencil(7)                                          # right half: stencil passes
    scissored_clear(ctx, sp.STENCIL_BUFFER_BIT, (2, 0, 2, 4))
    ctx.clear_depth(0.0)                                          # bottom half: depth fails
    scissored_clear(ctx, sp.DEPTH_BUFFER_BIT, (0, 0, 4, 2))
    ctx.enable(sp.STENCIL_TEST)
    ctx.enable(sp.DEPTH_TEST)
    ctx.stencil_func(sp.EQUAL, 7, 0xFF)
    ctx.stencil_op(sp.INCR, sp.INVERT, sp.REPLACE)
    ctx.color_ub(*QUAD_BYTES)
    ctx.draw(quad(z=0.0))                                         # depth 0.5
    # image rows: top half = depth passes, bottom half = depth fails
    # cols 0-1: stencil fails (0 -> INCR -> 1); cols 2-3: stencil passes
    expected_stencil = np.array([[1, 1, 7, 7], [1, 1, 7, 7],        # dppass: REPLACE 7
                                 [1, 1, 0xF8, 0xF8], [1, 1, 0xF8, 0xF8]])  # dpfail: INVERT
    expected_depth = np.array([[1.0, 1.0, 0.5, 0.5]] * 2 + [[0.0] * 4] * 2)
    expected_color = np.broadcast_to(np.array(CLEAR_BYTES, dtype=np.uint8), (4, 4, 4)).copy()
    expected_color[:2, 2:] = QUAD_BYTES
    assert_buffers(ctx, expected_stencil, expected_depth, expected_color, what="order test")


def test_stencil_buffer_is_untouched_while_the_test_is_disabled():
    ctx, before = stencil_scene()
    ctx.stencil_func(sp.NEVER, 0x33, 0xFF)
    ctx.stencil_op(sp.REPLACE, sp.REPLACE, sp.REPLACE)
    ctx.enable(sp.DEPTH_TEST)
    ctx.draw(quad(z=2 * QUAD_DEPTH - 1))
    state = FragmentState(depth_test=True)                        # NEVER must not matter
    passed, _, new_depth = model_fragment_tests(state, before[0], before[1],
                                                np.float32(QUAD_DEPTH))
    new_color = np.where(passed[..., None], np.array(QUAD_BYTES, np.uint8), before[2])
    assert_buffers(ctx, before[0], new_depth, new_color, what="stencil test disabled")


def test_stencil_writes_through_the_write_mask_when_drawn_repeatedly():
    """Counting with INCR_WRAP through write mask 0x0F wraps in the low nibble only;
    INCR clamps at 255 (17 draws of overlapping quads, compared with the model)."""
    ctx = sp.Context(8, 8)
    ctx.clear_stencil(0xF0)
    ctx.clear(sp.STENCIL_BUFFER_BIT)
    ctx.enable(sp.STENCIL_TEST)
    model = ctx.read_stencil()
    state = FragmentState(stencil_test=True, dppass=sp.INCR_WRAP, stencil_write_mask=0x0F)
    for i in range(17):
        mesh = rect_mesh([pixel_rect(ctx, 0, 0, 1 + (i % 8), 8)])
        covered = window_region(8, 8, (0, 0, 1 + (i % 8), 8))
        state.apply(ctx)
        ctx.draw(mesh)
        _, model, _ = model_fragment_tests(state, model, np.ones((8, 8), np.float32), 0.5,
                                           covered)
    assert_buffers(ctx, stencil=model, what="17 INCR_WRAP draws through 0x0F")
    assert model.min() >= 0xF0                                    # the high nibble survived
    state = replace(state, dppass=sp.INCR, stencil_write_mask=0xFF)
    state.apply(ctx)
    for _ in range(20):
        ctx.draw(FULL_SCREEN)
    assert np.all(ctx.read_stencil() == 255)


# ======================================================================================
# Depth
# ======================================================================================

def depth_pattern() -> np.ndarray:
    """256 stored depths (top row first), shuffled: an even spread over [0, 1], the
    quad's own depth 0.5 at several pixels and its float32 neighbours."""
    values = np.linspace(0.0, 1.0, 256).astype(np.float32)
    half = np.float32(0.5)
    values[[10, 100, 200]] = half
    values[[11, 101]] = np.nextafter(half, np.float32(0))
    values[[12, 201]] = np.nextafter(half, np.float32(1))
    return np.random.default_rng(7).permutation(values).reshape(16, 16)


TILTED_Z = (-0.9, 0.2, 0.9, -0.2)
"""NDC z at the corners of a tilted (planar) full-screen quad: z = 0.55 x + 0.35 y."""


def tilted_fragment_depths() -> np.ndarray:
    """The window depths of the tilted quad's fragments, as softpipe computes them
    (drawn with ALWAYS on a fresh context)."""
    ctx = sp.Context(16, 16)
    ctx.enable(sp.DEPTH_TEST)
    ctx.depth_func(sp.ALWAYS)
    ctx.draw(rect_mesh([(-1, -1, 1, 1)], z=TILTED_Z))
    depth = ctx.read_depth()
    # sanity: linear in screen space, and the plane of z = 0.55 x + 0.35 y
    ys, xs = np.mgrid[15:-1:-1, 0:16] + 0.5
    plane = (0.55 * (xs / 8 - 1) + 0.35 * (ys / 8 - 1) + 1) / 2
    np.testing.assert_allclose(depth, plane, atol=1e-6)
    return depth


@pytest.mark.parametrize("mask", [True, False], ids=["depth_mask_on", "depth_mask_off"])
@pytest.mark.parametrize("func", FUNC_NAMES)
def test_depth_func_matches_model(func, mask):
    state = FragmentState(depth_test=True, depth_func=FUNCS[func], depth_mask=mask)
    # 1. stored depths from 256 scissored clears, the flat quad at depth 0.5
    ctx = sp.Context(16, 16)
    ctx.clear_color(*(np.array(CLEAR_BYTES) / 255.0))
    ctx.clear(sp.COLOR_BUFFER_BIT)
    fill_depth(ctx, depth_pattern())
    ctx.color_ub(*QUAD_BYTES)
    before = snapshot(ctx)
    np.testing.assert_array_equal(before[1], depth_pattern())
    check_draw(ctx, before, state, np.float32(0.5))

    # 2. stored depths from draws: the tilted quad itself over the left half (so EQUAL
    #    passes there) and flat quads at depths 0.25 / 0.75 on the right; then the tilted
    #    quad is drawn with the state under test
    ctx = sp.Context(16, 16)
    ctx.clear_color(*(np.array(CLEAR_BYTES) / 255.0))
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.enable(sp.DEPTH_TEST)
    ctx.depth_func(sp.ALWAYS)
    ctx.enable(sp.SCISSOR_TEST)
    ctx.scissor(0, 0, 8, 16)
    tilted = rect_mesh([(-1, -1, 1, 1)], z=TILTED_Z)
    ctx.draw(tilted)
    ctx.disable(sp.SCISSOR_TEST)
    ctx.draw(rect_mesh([pixel_rect(ctx, 8, 0, 8, 8)], z=-0.5))
    ctx.draw(rect_mesh([pixel_rect(ctx, 8, 8, 8, 8)], z=0.5))
    ctx.color_ub(*QUAD_BYTES)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    before = snapshot(ctx)
    fragment = tilted_fragment_depths()
    np.testing.assert_array_equal(before[1][:, :8], fragment[:, :8])
    check_draw(ctx, before, state, fragment, mesh=tilted)


def test_depth_test_disabled_passes_everything_and_writes_no_depth():
    ctx = sp.Context(16, 16)
    fill_depth(ctx, depth_pattern())
    ctx.enable(sp.DEPTH_TEST)
    ctx.disable(sp.DEPTH_TEST)
    ctx.depth_func(sp.NEVER)
    ctx.depth_mask(True)
    ctx.color_ub(*QUAD_BYTES)
    ctx.draw(quad(z=-0.75))
    assert_buffers(ctx, depth=depth_pattern(),
                   color=np.broadcast_to(np.array(QUAD_BYTES, np.uint8), (16, 16, 4)),
                   what="depth test disabled")


def test_unused_buffers_are_not_allocated():
    """With the stencil (depth) test never enabled and that buffer never cleared, drawing
    does not allocate it; reading it back gives GL's default clear value."""
    ctx = sp.Context(8, 8)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    ctx.draw(FULL_SCREEN)
    assert ctx.framebuffer.stencil is None
    assert ctx.framebuffer.depth is None
    assert np.all(ctx.read_stencil() == 0) and np.all(ctx.read_depth() == 1.0)
    ctx.enable(sp.DEPTH_TEST)
    ctx.draw(FULL_SCREEN)
    assert ctx.framebuffer.stencil is None
    assert ctx.framebuffer.depth is not None
    assert np.all(ctx.read_depth() == 0.5)

    ctx = sp.Context(8, 8)
    ctx.enable(sp.STENCIL_TEST)
    ctx.stencil_op(sp.KEEP, sp.KEEP, sp.INCR)
    ctx.draw(FULL_SCREEN)
    assert ctx.framebuffer.depth is None
    assert ctx.framebuffer.stencil is not None
    assert np.all(ctx.read_stencil() == 1)


def test_default_state_is_gls():
    """Enabling the tests and blending with GL's default state changes nothing but what
    the defaults say: stencil ALWAYS/KEEP, depth LESS against the cleared 1.0, blend
    ONE/ZERO."""
    ctx = sp.Context(8, 8)
    ctx.clear_stencil(0x5A)
    ctx.clear(ALL_BUFFERS)
    for cap in (sp.STENCIL_TEST, sp.DEPTH_TEST, sp.BLEND):
        ctx.enable(cap)
    ctx.color(0.25, 0.5, 0.75, 0.125)
    ctx.draw(quad(z=0.5))                                         # depth 0.75
    assert_buffers(ctx, np.full((8, 8), 0x5A), np.full((8, 8), 0.75),
                   np.broadcast_to(model_unorm8([0.25, 0.5, 0.75, 0.125]), (8, 8, 4)),
                   what="default state")
    ctx.color(1.0, 1.0, 1.0, 1.0)
    ctx.draw(quad(z=0.5))                                         # LESS: equal depth fails
    assert np.all(ctx.read_pixels() == model_unorm8([0.25, 0.5, 0.75, 0.125]))


def test_color_mask_off_still_writes_depth_and_stencil():
    ctx = sp.Context(8, 8)
    ctx.clear_color(*(np.array(CLEAR_BYTES) / 255.0))
    ctx.clear(ALL_BUFFERS)
    ctx.enable(sp.DEPTH_TEST)
    ctx.enable(sp.STENCIL_TEST)
    ctx.stencil_op(sp.KEEP, sp.KEEP, sp.INCR)
    ctx.color_mask(False, False, False, False)
    ctx.color_ub(*QUAD_BYTES)
    ctx.draw(quad(z=-0.5))
    assert_buffers(ctx, np.ones((8, 8)), np.full((8, 8), 0.25),
                   np.broadcast_to(np.array(CLEAR_BYTES, np.uint8), (8, 8, 4)),
                   what="color_mask all off")


def test_scissor_comes_before_the_stencil_and_depth_tests():
    """Fragments outside the scissor box are discarded first: no stencil op runs."""
    ctx, before = stencil_scene()
    box = (3, 2, 20, 9)
    state = FragmentState(stencil_test=True, stencil_func=sp.LESS, stencil_ref=0x80,
                          sfail=sp.INVERT, dpfail=sp.DECR_WRAP, dppass=sp.INCR_WRAP,
                          depth_test=True)
    state.apply(ctx)
    ctx.enable(sp.SCISSOR_TEST)
    ctx.scissor(*box)
    ctx.draw(quad(z=2 * QUAD_DEPTH - 1))
    covered = window_region(*STENCIL_SIZE, box)
    passed, new_stencil, new_depth = model_fragment_tests(state, before[0], before[1],
                                                          np.float32(QUAD_DEPTH), covered)
    new_color = np.where(passed[..., None], np.array(QUAD_BYTES, np.uint8), before[2])
    assert_buffers(ctx, new_stencil, new_depth, new_color, what=f"scissor {box}")


# ======================================================================================
# Blending and the colour mask
# ======================================================================================

SOURCES = np.array([
    [0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0], [0.2, 0.4, 0.6, 0.8], [0.9, 0.1, 0.5, 0.25],
    [0.3, 0.7, 1.0, 0.5], [1.0, 0.0, 0.5, 0.0], [0.6, 0.6, 0.2, 1.0], [0.05, 0.95, 0.45, 0.7],
])
DESTINATIONS = np.array([
    [0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0], [0.5, 0.25, 0.75, 0.5], [0.1, 0.9, 0.3, 0.6],
    [0.8, 0.2, 0.4, 0.1], [0.33, 0.66, 0.99, 0.95], [0.7, 0.7, 0.0, 0.3], [0.45, 0.15, 0.85, 0.0],
])
CONSTANT = (0.3, 0.6, 0.9, 0.4)


def blend_scene(constant=CONSTANT):
    """8x8: column i is drawn with SOURCES[i] (per-vertex colours), GL row j was cleared
    to DESTINATIONS[j]."""
    ctx = sp.Context(len(SOURCES), len(DESTINATIONS))
    for j, rgba in enumerate(DESTINATIONS):
        ctx.clear_color(*rgba)
        scissored_clear(ctx, sp.COLOR_BUFFER_BIT, (0, j, ctx.width, 1))
    ctx.blend_color(*constant)
    ctx.enable(sp.BLEND)
    before = ctx.read_pixels()
    np.testing.assert_array_equal(before[::-1, 0], model_unorm8(DESTINATIONS))
    mesh = rect_mesh([pixel_rect(ctx, i, 0, 1, ctx.height) for i in range(ctx.width)],
                     colors=SOURCES)
    return ctx, before, mesh


def assert_blended(actual, src, dst_bytes, factors, constant=CONSTANT, what="",
                   channels=(True, True, True, True)):
    """Compare stored bytes with the model (tolerance in the module docstring), in the
    ``channels`` given."""
    exact = model_blend(src, dst_bytes / 255.0, *factors, constant=constant) * 255.0
    expected = np.rint(exact)
    ok = (actual == expected) | (np.abs(actual - exact) <= 0.5 + 1e-6) | ~np.array(channels)
    if not ok.all():
        index = tuple(np.argwhere(~ok)[0])
        names = ", ".join(NAME_OF_FACTOR[f] for f in factors)
        source = np.broadcast_to(src, actual.shape)[index[:2]]
        pytest.fail(f"blend ({names}) {what}: {np.count_nonzero(~ok)} channels differ; e.g. "
                    f"pixel {index[:2]} channel {index[2]}: src {source} "
                    f"dst {dst_bytes[index[:2]]} -> expected {exact[index]:.4f}, got "
                    f"{actual[index]}")


@pytest.mark.parametrize("src_factor", FACTOR_NAMES)
def test_blend_func_every_factor_pair_matches_model(src_factor):
    for dst_factor in FACTOR_NAMES:
        ctx, before, mesh = blend_scene()
        ctx.blend_func(FACTORS[src_factor], FACTORS[dst_factor])
        ctx.draw(mesh)
        factors = (FACTORS[src_factor], FACTORS[dst_factor]) * 2      # RGB and alpha alike
        assert_blended(ctx.read_pixels(), SOURCES[None, :, :], before, factors,
                       what="(glBlendFunc)")


BLEND_SEPARATE_CASES = [
    ("SRC_ALPHA", "ONE_MINUS_SRC_ALPHA", "ONE", "ZERO"),
    ("ONE", "ONE", "ZERO", "ONE"),
    ("DST_COLOR", "ZERO", "ONE_MINUS_DST_ALPHA", "DST_ALPHA"),
    ("ZERO", "SRC_COLOR", "SRC_ALPHA_SATURATE", "ONE_MINUS_SRC_ALPHA"),
    ("SRC_ALPHA_SATURATE", "ONE", "ONE_MINUS_CONSTANT_ALPHA", "CONSTANT_ALPHA"),
    ("CONSTANT_COLOR", "ONE_MINUS_CONSTANT_COLOR", "ZERO", "ZERO"),
    ("ONE_MINUS_DST_COLOR", "ONE_MINUS_SRC_COLOR", "DST_COLOR", "SRC_COLOR"),
    ("CONSTANT_ALPHA", "DST_ALPHA", "CONSTANT_COLOR", "ONE_MINUS_DST_COLOR"),
]


@pytest.mark.parametrize("factors", BLEND_SEPARATE_CASES, ids="-".join)
def test_blend_func_separate_matches_model(factors):
    ctx, before, mesh = blend_scene()
    values = tuple(FACTORS[name] for name in factors)
    ctx.blend_func_separate(*values)
    ctx.draw(mesh)
    assert_blended(ctx.read_pixels(), SOURCES[None, :, :], before, values,
                   what="(glBlendFuncSeparate)")
    # and the same four factors chosen at random, seeded
    rng = np.random.default_rng(sum(values))
    for _ in range(4):
        values = tuple(int(v) for v in rng.choice(list(FACTORS.values()), 4))
        ctx, before, mesh = blend_scene()
        ctx.blend_func_separate(*values)
        ctx.draw(mesh)
        assert_blended(ctx.read_pixels(), SOURCES[None, :, :], before, values,
                       what="(glBlendFuncSeparate, random)")


@pytest.mark.parametrize("constant", [(0.0, 0.0, 0.0, 0.0), (1.0, 0.5, 0.25, 0.75),
                                      (2.0, -1.0, 0.5, 1.5)], ids=str)
def test_blend_color_is_the_constant_and_is_clamped(constant):
    for factors in [("CONSTANT_COLOR", "ONE_MINUS_CONSTANT_COLOR"),
                    ("CONSTANT_ALPHA", "ONE_MINUS_CONSTANT_ALPHA"),
                    ("ONE_MINUS_CONSTANT_ALPHA", "CONSTANT_COLOR")]:
        ctx, before, mesh = blend_scene(constant)
        values = (FACTORS[factors[0]], FACTORS[factors[1]]) * 2
        ctx.blend_func(*values[:2])
        ctx.draw(mesh)
        assert_blended(ctx.read_pixels(), SOURCES[None, :, :], before, values,
                       constant=constant, what=f"blend_color{constant}")
    # changing the constant between draws takes effect
    ctx, before, mesh = blend_scene((0.0, 0.0, 0.0, 0.0))
    ctx.blend_func(sp.CONSTANT_COLOR, sp.ZERO)
    ctx.blend_color(*constant)
    ctx.draw(mesh)
    values = (sp.CONSTANT_COLOR, sp.ZERO, sp.CONSTANT_COLOR, sp.ZERO)
    assert_blended(ctx.read_pixels(), SOURCES[None, :, :], before, values,
                   constant=constant, what="after blend_color()")


@pytest.mark.parametrize("source", [(2.0, -1.0, 0.6, 1.5), (0.5, 3.0, -0.5, -0.25),
                                    (-2.0, 0.25, 1.0001, 0.5)], ids=str)
def test_blend_source_colour_is_clamped_first(source):
    """The current colour (ctx.color, lighting off) out of [0, 1] is clamped before the
    blend factors see it, and the blended result is clamped again."""
    for factors in [("ONE", "ONE"), ("SRC_ALPHA", "ONE_MINUS_SRC_ALPHA"),
                    ("ONE_MINUS_SRC_COLOR", "SRC_COLOR"), ("SRC_ALPHA_SATURATE", "ONE"),
                    ("ONE", "ZERO")]:
        ctx, before, _ = blend_scene()
        ctx.blend_func(FACTORS[factors[0]], FACTORS[factors[1]])
        ctx.color(*source)
        ctx.draw(FULL_SCREEN)
        values = (FACTORS[factors[0]], FACTORS[factors[1]]) * 2
        assert_blended(ctx.read_pixels(), np.array(source), before, values,
                       what=f"source {source}")


@pytest.mark.parametrize("mask", list(itertools.product((True, False), repeat=4)),
                         ids=lambda m: "".join("RGBA"[i] if on else "-" for i, on in enumerate(m)))
def test_color_mask_per_channel(mask):
    ctx, before, mesh = blend_scene()
    ctx.disable(sp.BLEND)
    ctx.color_mask(*mask)
    ctx.draw(mesh)
    actual = ctx.read_pixels()
    np.testing.assert_array_equal(actual[..., ~np.array(mask)], before[..., ~np.array(mask)])
    # the source written as is: blend (ONE, ZERO), with the blend tolerance since the
    # interpolated colour (0.9 * 255 = 229.5, say) may sit on a rounding boundary
    assert_blended(actual, SOURCES[None, :, :], before, (sp.ONE, sp.ZERO) * 2,
                   what=f"color_mask{mask}", channels=mask)
    # with blending on, masked channels keep the destination, the others are blended
    ctx, before, mesh = blend_scene()
    ctx.blend_func(sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA)
    ctx.color_mask(*mask)
    ctx.draw(mesh)
    actual = ctx.read_pixels()
    np.testing.assert_array_equal(actual[..., ~np.array(mask)], before[..., ~np.array(mask)])
    values = (sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA, sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA)
    assert_blended(actual, SOURCES[None, :, :], before, values, what=f"color_mask{mask}",
                   channels=mask)


def test_blending_skips_fragments_that_fail_a_test():
    ctx, before, mesh = blend_scene()
    ctx.blend_func(sp.ONE, sp.ONE)
    ctx.clear_depth(1.0)
    ctx.clear(sp.DEPTH_BUFFER_BIT)
    ctx.clear_depth(0.0)
    scissored_clear(ctx, sp.DEPTH_BUFFER_BIT, (0, 0, ctx.width, 4))   # GL rows 0-3 fail
    ctx.enable(sp.DEPTH_TEST)
    ctx.draw(mesh)
    actual = ctx.read_pixels()
    np.testing.assert_array_equal(actual[4:], before[4:])          # image rows 4-7: GL 0-3
    assert_blended(actual[:4], SOURCES[None, :, :], before[:4], (sp.ONE,) * 4,
                   what="depth-passing rows")


# ======================================================================================
# glClear
# ======================================================================================

def cleared_context(width=12, height=10):
    ctx = sp.Context(width, height)
    ctx.clear_color(0.2, 0.4, 0.6, 0.8)
    ctx.clear_depth(0.25)
    ctx.clear_stencil(0x5A)
    ctx.clear(ALL_BUFFERS)
    return ctx


@pytest.mark.parametrize("box", [(2, 3, 5, 4), (-3, 5, 10, 100), (0, 0, 12, 1), (4, 4, 0, 3),
                                 (20, 20, 5, 5)], ids=str)
def test_clear_honours_scissor_and_write_masks(box):
    width, height = 12, 10
    for color_mask in [(True, True, True, True), (True, False, True, False),
                       (False, False, False, False)]:
        for depth_mask in (True, False):
            for stencil_mask in (0xFF, 0x0F, 0xA5, 0x00):
                ctx = cleared_context(width, height)
                stencil, depth, color = snapshot(ctx)
                ctx.enable(sp.SCISSOR_TEST)
                ctx.scissor(*box)
                ctx.color_mask(*color_mask)
                ctx.depth_mask(depth_mask)
                ctx.stencil_mask(stencil_mask)
                ctx.clear_color(0.9, 0.1, 0.3, 0.5)
                ctx.clear_depth(0.75)
                ctx.clear_stencil(0xC3)
                ctx.clear(ALL_BUFFERS)
                region = window_region(width, height, box)
                assert_buffers(
                    ctx, model_clear(stencil, 0xC3, region, stencil_mask),
                    model_clear(depth, 0.75, region, depth_mask),
                    model_clear(color, model_unorm8([0.9, 0.1, 0.3, 0.5]), region, color_mask),
                    what=f"clear in {box}, masks {color_mask}, {depth_mask}, {stencil_mask:#x}")


def test_clear_of_one_buffer_leaves_the_others():
    ctx = cleared_context()
    stencil, depth, color = snapshot(ctx)
    ctx.clear_color(1.0, 1.0, 1.0, 1.0)
    ctx.clear_depth(1.0)
    ctx.clear_stencil(0)
    everywhere = np.ones(stencil.shape, dtype=bool)
    ctx.clear(sp.DEPTH_BUFFER_BIT)
    assert_buffers(ctx, stencil, np.ones_like(depth), color, what="clear(DEPTH)")
    ctx.clear(sp.STENCIL_BUFFER_BIT)
    assert_buffers(ctx, np.zeros_like(stencil), np.ones_like(depth), color, what="clear(STENCIL)")
    ctx.clear(sp.COLOR_BUFFER_BIT)
    assert_buffers(ctx, color=model_clear(color, (255, 255, 255, 255), everywhere),
                   what="clear(COLOR)")


def test_clear_ignores_the_scissor_box_while_the_test_is_off_and_ignores_the_viewport():
    ctx = cleared_context()
    ctx.scissor(1, 1, 2, 2)                                       # set but not enabled
    ctx.viewport(3, 3, 4, 4)                                      # clears ignore the viewport
    ctx.clear_color(0.0, 1.0, 0.0, 1.0)
    ctx.clear_depth(0.5)
    ctx.clear_stencil(9)
    ctx.clear(ALL_BUFFERS)
    assert_buffers(ctx, np.full((10, 12), 9), np.full((10, 12), 0.5),
                   np.broadcast_to(np.array([0, 255, 0, 255], np.uint8), (10, 12, 4)),
                   what="scissor off, small viewport")


def test_clear_values_are_clamped_and_masked():
    ctx = sp.Context(4, 3)
    ctx.clear_color(2.0, -1.0, 0.5, 0.25)                         # 0.5 * 255 = 127.5 -> 128
    ctx.clear_depth(1.5)
    ctx.clear_stencil(0x1234)                                     # low 8 bits: 0x34
    ctx.clear(ALL_BUFFERS)
    assert_buffers(ctx, np.full((3, 4), 0x34), np.ones((3, 4)),
                   np.broadcast_to(np.array([255, 0, 128, 64], np.uint8), (3, 4, 4)),
                   what="out-of-range clear values")
    ctx.clear_depth(-3.0)
    ctx.clear_stencil(-1)                                         # all ones: 0xFF
    ctx.clear(sp.DEPTH_BUFFER_BIT | sp.STENCIL_BUFFER_BIT)
    assert_buffers(ctx, np.full((3, 4), 0xFF), np.zeros((3, 4)), what="negative clear values")


def test_read_back_has_the_top_row_first():
    """A scissored clear of GL row 0 (the bottom) shows up in the last image row."""
    ctx = cleared_context(5, 4)
    ctx.clear_color(1.0, 0.0, 0.0, 1.0)
    ctx.clear_depth(1.0)
    ctx.clear_stencil(1)
    scissored_clear(ctx, ALL_BUFFERS, (0, 0, 5, 1))
    assert np.all(ctx.read_pixels()[-1] == [255, 0, 0, 255])
    assert np.all(ctx.read_pixels()[:-1] == model_unorm8([0.2, 0.4, 0.6, 0.8]))
    assert np.all(ctx.read_depth()[-1] == 1.0) and np.all(ctx.read_depth()[:-1] == 0.25)
    assert np.all(ctx.read_stencil()[-1] == 1) and np.all(ctx.read_stencil()[:-1] == 0x5A)
    # and a draw into the bottom-left pixel lands in the last row, first column
    ctx.color_ub(0, 0, 255, 255)
    ctx.draw(rect_mesh([pixel_rect(ctx, 0, 0, 1, 1)]))
    assert list(ctx.read_pixels()[-1, 0]) == [0, 0, 255, 255]
    assert list(ctx.read_pixels()[-1, 1]) == [255, 0, 0, 255]
