"""Multisampling against Mesa's llvmpipe at 4 samples per pixel (the only count it has):
its sample positions, per-sample coverage of random triangles, the resolve, the stencil
test per sample (every demo at 4 samples is in test_demos_vs_gl.py)."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

import softpipe as sp
from softpipe.gl import GLContext
from softpipe.gl.shared import shared_context
from softpipe.pipeline.samples import SAMPLE_POSITIONS

from .test_coverage_vs_gl import SIZE, distance_to_edges, random_triangles, window_triangle_mesh

SAMPLE_POSITION = 0x8E50


def test_sample_positions_are_those_llvmpipe_reports():
    ctx = GLContext(8, 8, samples=4)
    shared = shared_context()
    with shared.current() as g:
        g.glBindFramebuffer(0x8D40, ctx.framebuffer.fbo)
        address = shared.egl.get_proc_address(b"glGetMultisamplefv")
        get = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint,
                               ctypes.POINTER(ctypes.c_float))(address)
        reported = []
        for index in range(4):
            position = (ctypes.c_float * 2)()
            get(SAMPLE_POSITION, index, position)
            reported.append(tuple(position))
    assert reported == list(SAMPLE_POSITIONS[4])


def test_per_sample_coverage_equals_llvmpipe_for_2000_random_triangles():
    """Each triangle drawn alone, white on black; every sample compared. Differing samples
    are explained as at one sample (tests/gl/test_coverage_vs_gl.py): a triangle crossing
    the viewport border, which llvmpipe clips and snaps again, and a sample within 1/512
    px of an edge line. Where the coverage agrees, so does the resolve."""
    ours, theirs = sp.Context(SIZE, SIZE, samples=4), GLContext(SIZE, SIZE, samples=4)
    offsets = np.array(SAMPLE_POSITIONS[4])
    differing = covered = 0
    for corners in random_triangles(2000):
        mesh = window_triangle_mesh(corners)
        images = []
        for ctx in (ours, theirs):
            ctx.clear(sp.COLOR_BUFFER_BIT)
            ctx.draw(mesh)
            images.append((ctx.read_samples()[..., 0] > 0, ctx.read_pixels()))
        (a, a_resolved), (b, b_resolved) = images
        covered += int(b.sum())
        rows, cols, samples = np.nonzero(a != b)
        if len(rows) == 0:
            assert np.array_equal(a_resolved, b_resolved)
            continue
        differing += len(rows)
        window = (mesh.positions[:, :2] + 1) * (SIZE / 2)
        assert (window < 0).any() or (window > SIZE).any()
        points = np.column_stack([cols, SIZE - 1 - rows]) + offsets[samples]
        assert distance_to_edges(points, window).max() < 1 / 512
    assert covered > 400_000                      # the set is not trivially empty
    print(f"{differing} differing samples of {2000 * SIZE * SIZE * 4:,}")
    # Measured: 428 differing samples of 32,768,000 (1.3e-5; 3.1e-5 of the pixels at one
    # sample), all of the kind above; where coverage agrees, the resolve is equal.
    assert differing / (2000 * SIZE * SIZE * 4) <= 1e-4


def test_stencil_clips_per_sample_like_llvmpipe():
    """The planar mirror's mechanism: a floor marks stencil 1 with colour masked, then a
    quad drawn where stencil is 1; every colour sample equal."""
    images = []
    for ctx in (sp.Context(SIZE, SIZE, samples=4), GLContext(SIZE, SIZE, samples=4)):
        ctx.clear(sp.COLOR_BUFFER_BIT | sp.STENCIL_BUFFER_BIT)
        ctx.enable(sp.STENCIL_TEST)
        ctx.stencil_func(sp.ALWAYS, 1, 0xFF)
        ctx.stencil_op(sp.KEEP, sp.KEEP, sp.REPLACE)
        ctx.color_mask(False, False, False, False)
        ctx.draw(window_triangle_mesh(np.array([[2.3, 3.1], [29.7, 8.4], [12.2, 30.6]])))
        ctx.color_mask(True, True, True, True)
        ctx.stencil_func(sp.EQUAL, 1, 0xFF)
        ctx.draw(window_triangle_mesh(np.array([[-9.0, -9.0], [80.0, -9.0], [-9.0, 80.0]])))
        images.append(ctx.read_samples())
    assert np.array_equal(*images)
    partial = (images[0][..., 0] > 0).any(axis=2) & ~(images[0][..., 0] > 0).all(axis=2)
    assert partial.sum() > 30


def test_a_sample_count_llvmpipe_lacks_is_refused_naming_samples():
    shared = shared_context()
    with shared.current() as g:
        most = g.get_integer(0x8D57)                                  # GL_MAX_SAMPLES
    if most >= 16:
        pytest.skip(f"this GL offers {most} samples")
    with pytest.raises(ValueError, match=f"samples: this GL offers at most {most}"):
        GLContext(8, 8, samples=16)
