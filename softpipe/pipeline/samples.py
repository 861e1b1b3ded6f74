"""Sample positions for multisample rasterization (GL_MULTISAMPLE, GL 4.6 section 14.3.1).

GL leaves the positions to the implementation; glGetMultisamplefv(GL_SAMPLE_POSITION)
reports them. softpipe uses the standard sample locations of Vulkan and Direct3D, as
Mesa's llvmpipe does: for 4 samples llvmpipe reports exactly :data:`SAMPLE_POSITIONS`
``[4]`` (measured with Mesa 22.3), and per-sample coverage matches it
(tests/gl/test_multisample_vs_gl.py). llvmpipe offers only 4 samples, so the tables for
2, 8 and 16 are the standard ones, read the same way.

Each position is (x, y) inside the pixel, x to the right and y **up** from the pixel's
lower-left corner (GL window coordinates): pixel (i, j)'s sample k lies at
(i + x_k, j + y_k). All are multiples of 1/16 pixel, so they are exact on the 1/256 grid
the edge functions use, and every sample obeys the same tie rule: shared edges stay
watertight per sample.
"""

from __future__ import annotations

from .setup import SUBPIXEL

SAMPLE_POSITIONS: dict[int, tuple[tuple[float, float], ...]] = {
    1: ((0.5, 0.5),),
    2: ((0.75, 0.75), (0.25, 0.25)),
    4: ((0.375, 0.125), (0.875, 0.375), (0.125, 0.625), (0.625, 0.875)),
    8: ((0.5625, 0.3125), (0.4375, 0.6875), (0.8125, 0.5625), (0.3125, 0.1875),
        (0.1875, 0.8125), (0.0625, 0.4375), (0.6875, 0.9375), (0.9375, 0.0625)),
    16: ((0.5625, 0.5625), (0.4375, 0.3125), (0.3125, 0.625), (0.75, 0.4375),
         (0.1875, 0.375), (0.625, 0.8125), (0.8125, 0.6875), (0.6875, 0.1875),
         (0.375, 0.875), (0.5, 0.0625), (0.25, 0.125), (0.125, 0.75),
         (0.0, 0.5), (0.9375, 0.25), (0.875, 0.9375), (0.0625, 0.0)),
}
"""The sample positions for each sample count softpipe offers (``Context(samples=N)``)."""

SAMPLE_COUNTS = tuple(SAMPLE_POSITIONS)


def sample_offsets(samples: int, multisample: bool) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The x and the y offsets of the samples inside a pixel, in 1/256 pixel.

    With ``multisample`` False (glDisable(GL_MULTISAMPLE) on a multisample buffer) every
    sample takes the pixel centre: GL then rasterizes as with one sample and sets full
    coverage, and lets the depth be the centre's for every sample (GL 4.6 section 14.3.1),
    which is what centred samples give.
    """
    if not multisample:
        return (SUBPIXEL // 2,) * samples, (SUBPIXEL // 2,) * samples
    positions = SAMPLE_POSITIONS[samples]
    return (tuple(int(x * SUBPIXEL) for x, _ in positions),
            tuple(int(y * SUBPIXEL) for _, y in positions))
