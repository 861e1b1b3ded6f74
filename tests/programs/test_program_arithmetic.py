"""A fragment program's arithmetic is GLSL's: a division by zero is inf, NaN or 0, never
an exception that stops the loop half way through the frame."""

from __future__ import annotations

import numpy as np

import softpipe as sp


@sp.fragment_program(uniforms={"zero": ()})
def divided_by_zero(zero):
    """1 / 0 = inf (clamped to 1), 0 / 0 = NaN, 7 // 0 = 0 (Numba's numpy error model)."""
    whole = 7 // int(zero)
    return (1.0 / zero, float(whole), 0.5, 1.0)


def clip_only(attributes, uniforms):
    return sp.VertexOutput(attributes["position"] @ uniforms["modelViewProj"].T, {})


def test_a_division_by_zero_draws_the_whole_frame():
    ctx = sp.Context(64, 64)
    quad = sp.Mesh([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    ctx.draw(quad, sp.Program(clip_only, divided_by_zero), uniforms={"zero": 0.0})
    image = ctx.read_pixels()
    assert np.all(image[..., 0] == 255) and np.all(image[..., 1] == 0)
    assert np.all(image[..., 2] == 128)
