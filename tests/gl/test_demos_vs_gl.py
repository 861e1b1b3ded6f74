"""Every demo of ``python -m softpipe.demo``, and the cached projected shadow, drawn by the
same calls in softpipe and in the GL twin (llvmpipe): >= 99.5 % of pixels within 2/255,
and >= 99.9 % at 4 samples per pixel (resolved)."""

from __future__ import annotations

import pytest

import softpipe as sp
from softpipe import demo
from softpipe.gl import GLContext, GLDevice
from softpipe.lecture import shadow
from tests.conftest import agreement


@pytest.mark.parametrize("name", sorted(demo.DEMOS))
@pytest.mark.parametrize("phase", [0.0, 0.3])
@pytest.mark.parametrize("samples", [1, 4])
def test_each_demo_agrees_with_llvmpipe(name, phase, samples):
    width, height = demo.DEMOS[name].size
    images = []
    for context_type in (sp.Context, GLContext):
        ctx = context_type(width // 2, height // 2, samples=samples)
        demo.DEMOS[name].draw(ctx, demo.Frame(phase=phase))
        images.append(ctx.read_pixels())
    share = agreement(*images)
    print(f"{name} at phase {phase}, {samples} sample(s): {100 * share:.3f} % of pixels "
          "within 2/255")
    # Measured at 4 samples: 99.995 % to 100 % (at most 6 of 76,800 pixels differ by more).
    assert share >= (0.995 if samples == 1 else 0.999)


def test_the_cached_shadow_agrees_with_llvmpipe():
    """The texture rendered and the textured ground drawn by each side with its own
    context: DECAL's Numba half and its GLSL half sample the same float texels."""
    images = []
    for device in (None, GLDevice):
        ctx = sp.Context(320, 240, device=device)
        shadow.set_up_view(ctx)
        shadow.render_scene_cached(ctx, shadow.ShadowTexture(device=device))
        images.append(ctx.read_pixels())
    share = agreement(*images)
    print(f"cached shadow: {100 * share:.3f} % of pixels within 2/255")
    assert share >= 0.995
