"""Multisampling (``Context(samples=N)``, GL_MULTISAMPLE) against GL's rules, without GL:
coverage per sample at the positions' table, one shading per pixel, per-sample tests,
blending and clears, the resolve, and GL_MULTISAMPLE disabled. The comparison with
llvmpipe is tests/gl/test_multisample_vs_gl.py; watertightness per sample is in
test_rasterization.py."""

import numpy as np
import pytest

import softpipe as sp
from softpipe import demo
from softpipe.pipeline.samples import SAMPLE_POSITIONS
from softpipe.programs import DECAL
from softpipe.textures import Texture2D
from tests.conftest import quad

SIZE = 32


def window_mesh(corners, z=0.0) -> sp.Mesh:
    """A triangle with corners in window coordinates of a SIZE x SIZE context."""
    corners = np.asarray(corners, dtype=float)
    return sp.Mesh(np.column_stack([corners / (SIZE / 2) - 1, np.full(3, z)]), [[0, 1, 2]])


def test_context_validates_samples():
    with pytest.raises(ValueError, match="samples: expected one of 1, 2, 4, 8, 16, got 3"):
        sp.Context(8, 8, samples=3)
    with pytest.raises(TypeError, match="samples"):
        sp.Context(8, 8, samples=4.0)
    ctx = sp.Context(8, 8, samples=4)
    assert ctx.samples == 4 and ctx.is_enabled(sp.MULTISAMPLE)      # GL's initial value
    with pytest.raises(NotImplementedError, match="samples=1"):
        ctx.trace_pixels([(1, 1)])
    with pytest.raises(ValueError, match="buffer"):
        ctx.read_samples("colour")


@pytest.mark.parametrize("samples", [2, 4, 8, 16])
def test_a_vertical_edge_through_a_pixel_covers_the_samples_left_of_it(samples):
    """A triangle whose right edge is x = 10.5 covers, in column 10, the samples with
    x_k < 0.5 (the table read directly); the resolve is the share of them, rounded."""
    ctx = sp.Context(SIZE, SIZE, samples=samples)
    ctx.draw(window_mesh([[-40, -4], [10.5, -4], [10.5, 80]]))
    left = np.array([x < 0.5 for x, _ in SAMPLE_POSITIONS[samples]])
    covered = ctx.read_samples()[:, 10, :, 0] == 255
    assert np.array_equal(covered, np.broadcast_to(left, covered.shape))
    assert np.all(ctx.read_samples()[:, :10] == 255)
    assert np.all(ctx.read_samples()[:, 11:] == 0)
    assert np.all(ctx.read_pixels()[:, 10, 0] == np.rint(255 * left.mean()))


def test_interior_pixels_shade_once_at_the_centre_as_one_sample_does():
    """Pixels a triangle covers wholly get the one-sample image's colour exactly: the
    program runs once, at the pixel centre, with the same barycentrics."""
    rng = np.random.default_rng(5)
    texture = Texture2D(rng.uniform(0, 1, (16, 16, 3)).astype(np.float32))
    mesh = quad(-0.9, -0.8, 0.7, 0.95, texcoords=[[0, 0], [1, 0], [1, 1], [0, 1]])
    images = []
    for samples in (1, 4):
        ctx = sp.Context(SIZE, SIZE, samples=samples)
        ctx.draw(mesh, DECAL, textures={"decalMap": texture})
        images.append(ctx.read_samples())
    one, four = images
    # pixels all of whose samples are covered, away from the diagonal the two triangles
    # share (window corners (0.8, 1.6) and (27.2, 31.2)), rows top first
    x, y = np.meshgrid(np.arange(SIZE) + 0.5, np.arange(SIZE)[::-1] + 0.5)
    direction = np.array([26.4, 29.6]) / np.hypot(26.4, 29.6)
    distance = np.abs((x - 0.8) * direction[1] - (y - 1.6) * direction[0])
    whole = (four[..., 3] == 255).all(axis=2) & (distance > 1.0)
    assert whole.sum() > 300
    assert np.array_equal(four[whole], np.repeat(one[whole], 4, axis=1))


def test_disabled_multisample_rasterizes_as_one_sample_with_full_coverage():
    """glDisable(GL_MULTISAMPLE) on a multisample buffer: every sample takes the value
    the one-sample framebuffer gets (GL 4.6 section 14.3.1), on the lit demo with depth."""
    width, height = 80, 60
    one = sp.Context(width, height)
    demo.DEMOS["mirror"].draw(one, demo.Frame(phase=0.3))
    four = sp.Context(width, height, samples=4)
    four.disable(sp.MULTISAMPLE)
    demo.DEMOS["mirror"].draw(four, demo.Frame(phase=0.3))
    expected = one.read_pixels()[:, :, None]
    assert np.array_equal(four.read_samples(), np.broadcast_to(expected, (height, width, 4, 4)))
    assert np.array_equal(four.read_pixels(), one.read_pixels())


def test_stencil_clips_per_sample():
    """A floor writes stencil 1 (colour masked), then a quad is drawn where stencil is 1:
    its samples are exactly the floor's, also in the pixels the floor's edges cross (the
    planar mirror's reflection keeps to the floor's sample coverage this way)."""
    ctx = sp.Context(SIZE, SIZE, samples=4)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.STENCIL_BUFFER_BIT)
    ctx.enable(sp.STENCIL_TEST)
    ctx.stencil_func(sp.ALWAYS, 1, 0xFF)
    ctx.stencil_op(sp.KEEP, sp.KEEP, sp.REPLACE)
    ctx.color_mask(False, False, False, False)
    ctx.draw(window_mesh([[2.3, 3.1], [29.7, 8.4], [12.2, 30.6]]))
    ctx.color_mask(True, True, True, True)
    ctx.stencil_func(sp.EQUAL, 1, 0xFF)
    ctx.stencil_op(sp.KEEP, sp.KEEP, sp.KEEP)
    ctx.draw(quad())
    floor = ctx.read_samples("stencil") == 1
    drawn = ctx.read_samples()[..., 0] == 255
    assert np.array_equal(drawn, floor)
    partial = floor.any(axis=2) & ~floor.all(axis=2)
    assert partial.sum() > 30                         # the edges cross many pixels


def test_blending_reads_each_samples_own_colour():
    """A half-covered column, then a translucent quad blended over everything: each sample
    is 0.5 src + 0.5 its own stored colour."""
    ctx = sp.Context(SIZE, SIZE, samples=4)
    ctx.draw(window_mesh([[-40, -4], [10.5, -4], [10.5, 80]]))
    before = ctx.read_samples().astype(float) / 255
    ctx.enable(sp.BLEND)
    ctx.blend_func(sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA)
    ctx.color(0.2, 0.6, 1.0, 0.5)
    ctx.draw(quad())
    expected = 0.5 * np.array([0.2, 0.6, 1.0, 0.5]) + 0.5 * before
    assert np.abs(ctx.read_samples() - expected * 255).max() <= 0.5 + 1e-9
    column = ctx.read_samples()[:, 10, :, 0]
    assert np.all(column.max(axis=1) - column.min(axis=1) > 100)   # samples of a pixel differ


def test_clears_write_every_sample_inside_the_scissor_box():
    ctx = sp.Context(SIZE, SIZE, samples=8)
    ctx.clear_color(1.0, 0.0, 0.0, 1.0)
    ctx.clear_depth(0.25)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.enable(sp.SCISSOR_TEST)
    ctx.scissor(4, 6, 10, 5)
    ctx.clear_color(0.0, 0.0, 1.0, 1.0)
    ctx.color_mask(False, False, True, False)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    samples = ctx.read_samples()[::-1]                # rows bottom first, as GL's y
    inside = np.zeros((SIZE, SIZE), bool)
    inside[6:11, 4:14] = True
    assert np.all(samples[inside] == [255, 0, 255, 255])
    assert np.all(samples[~inside] == [255, 0, 0, 255])
    assert np.all(ctx.read_samples("depth") == np.float32(0.25))


def test_a_pixel_centre_beyond_the_horizon_is_shaded_at_a_covered_sample():
    """A triangle from w = 1 to w = 1e6: 1/w falls to about 0 at its far edge (y = 62.3)
    and below 0 just beyond it, where the centres of the partly covered pixels of row 62
    lie. Those pixels are shaded
    at a covered sample, so every colour stays an interpolation of the corners' (in
    [0, 1], an HDR buffer shows any other value)."""
    size = 64
    window = np.array([[2.0, 1.7], [61.6, 62.3], [3.1, 62.3]])
    w = np.array([1.0, 1e6, 1e6])
    ndc = window / (size / 2) - 1
    clip = np.column_stack([ndc * w[:, None], np.zeros(3), w])
    # the pixels partly covered whose centre has 1/w <= 0 (the reference, in plain NumPy)
    edge = window[2] - window[0], window[1] - window[0]
    area = edge[0][0] * edge[1][1] - edge[0][1] * edge[1][0]
    centres = np.stack(np.meshgrid(np.arange(size) + 0.5, np.arange(size) + 0.5), -1) - window[0]
    b2 = (centres[..., 0] * edge[1][1] - centres[..., 1] * edge[1][0]) / area
    b1 = (edge[0][0] * centres[..., 1] - edge[0][1] * centres[..., 0]) / area
    inv_w = (1 - b1 - b2) / w[0] + b1 / w[1] + b2 / w[2]
    ctx = sp.Context(size, size, hdr=True, samples=16)
    ctx.draw(sp.Mesh(clip, [[0, 1, 2]], colors=np.eye(3)))
    colour = ctx.read_samples()[::-1]
    touched = (colour[..., 3] > 0).any(axis=2)
    assert (touched & (inv_w <= 0)).sum() >= 1
    assert np.isfinite(colour).all()
    assert colour.min() >= -1e-6 and colour.max() <= 1 + 1e-6


@pytest.mark.parametrize("samples", [2, 4, 8, 16])
def test_the_resolve_is_the_mean_rounded_half_to_even(samples):
    """Framebuffer.resolved_color against NumPy's float mean and rint, on random samples
    (ties included: sums of 8-bit values divided by a power of two)."""
    from softpipe.pipeline.framebuffer import Framebuffer
    framebuffer = Framebuffer(37, 23, samples=samples)
    rng = np.random.default_rng(samples)
    framebuffer.color[:] = rng.integers(0, 256, framebuffer.color.shape, dtype=np.uint8)
    framebuffer.color[:5] = rng.integers(0, 2, framebuffer.color[:5].shape) * 255  # ties
    expected = np.rint(framebuffer.color.astype(np.float64).mean(axis=2)).astype(np.uint8)
    assert np.array_equal(framebuffer.resolved_color(), expected)


def test_a_framebuffer_larger_than_the_machines_memory_is_refused_before_allocating():
    """16384^2 pixels of 16 samples need 36 GiB of colour, depth and stencil: refused with
    the sizes named, not left for the kernel to kill the process at the first clear."""
    from softpipe.pipeline.framebuffer import framebuffer_bytes, physical_memory
    memory = physical_memory()
    if memory is None or memory >= framebuffer_bytes(16384, 16384, False, 16):
        pytest.skip("this machine could hold it")
    with pytest.raises(ValueError, match=r"width, height, samples: .* needs 36\.0 GiB"):
        sp.Context(16384, 16384, samples=16)
