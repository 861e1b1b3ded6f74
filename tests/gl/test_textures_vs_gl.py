"""Textures against llvmpipe: the same texels sampled by softpipe and by a GLSL shader
in the GL twin (references from GL, never from softpipe).

Cube maps: 10,000 directions go to GL as a 100 x 100 RGBA32F texture read with texelFetch
at gl_FragCoord, each fragment writes ``textureLod(env, dir, 0.0)`` to an RGBA32F
framebuffer; softpipe samples the same float32 directions with ``CubeMap.sample``.
2D: a receding textured plane drawn by softpipe (a fragment program with exact
derivatives) and by GL (implicit derivatives on 2x2 quads).
"""

from __future__ import annotations

import numpy as np
import pytest

import softpipe as sp
from softpipe.gl import GLContext, GLSLProgram
from softpipe.programs import DECAL
from softpipe.textures import CubeMap, Texture2D, cube_face
from tests.conftest import FULL_SCREEN, agreement, pixel_difference, quad, set_camera

from .twin_helpers import DECAL_GLSL, both

SIDE = 100
POSITION_VERTEX = """#version 330 core
in vec4 position;
void main() { gl_Position = position; }
"""
CUBE_LOOKUP = GLSLProgram(POSITION_VERTEX, """#version 330 core
uniform samplerCube env;
uniform sampler2D directions;
uniform float lod;
out vec4 frag_color;
void main() {
    vec3 r = texelFetch(directions, ivec2(gl_FragCoord.xy), 0).xyz;
    frag_color = textureLod(env, r, lod);
}
""")


def gl_cube_lookup(cube: CubeMap, directions: np.ndarray, lod: float = 0.0) -> np.ndarray:
    """llvmpipe's textureLod(env, r, lod) for up to SIDE * SIDE directions: (N, 4)."""
    n = len(directions)
    grid = np.zeros((SIDE * SIDE, 3), dtype=np.float32)
    grid[:n] = directions
    directions_texture = Texture2D(grid.reshape(SIDE, SIDE, 3), min_filter=sp.NEAREST,
                                   mag_filter=sp.NEAREST)
    twin = GLContext(SIDE, SIDE, hdr=True)
    twin.draw(FULL_SCREEN, CUBE_LOOKUP, uniforms={"lod": lod},
              textures={"env": cube, "directions": directions_texture})
    rows = twin.read_pixels_float()[::-1]           # GL's rows: row j at gl_FragCoord.y
    return rows.reshape(-1, 4)[:n].astype(np.float64)


def random_cube(size: int, seed: int, **kwargs) -> CubeMap:
    rng = np.random.default_rng(seed)
    return CubeMap(rng.random((6, size, size, 4), dtype=np.float32), **kwargs)


def random_directions(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, 3)).astype(np.float32)


def near_tie(directions: np.ndarray) -> np.ndarray:
    """Directions whose two largest |components| are within 1e-6 (relative): the face
    is a tie up to float32 rounding."""
    magnitudes = np.sort(np.abs(directions.astype(np.float64)), axis=1)
    return magnitudes[:, 2] - magnitudes[:, 1] <= 1e-6 * magnitudes[:, 2]


def near_texel_edge(directions: np.ndarray, size: int) -> np.ndarray:
    """Directions whose face coordinate s N or t N is within 1e-4 texel of an integer:
    NEAREST there depends on float32 vs float64 rounding of s = (sc/|ma| + 1)/2."""
    st = np.array([cube_face(*map(float, r))[1:] for r in directions]) * size
    return np.any(np.abs(st - np.round(st)) < 1e-4, axis=1)


def test_face_table_rows_and_ties_match_llvmpipe():
    """Each table row (a direction well inside each face), the lecture's example, the
    exact ties, the zero vector and extreme magnitudes pick the same face and texel."""
    faces = np.zeros((6, 4, 4, 4), dtype=np.float32)
    for f in range(6):                              # texel (i, j) of face f encodes f, i, j
        faces[f, :, :, 0] = f / 8
        faces[f, :, :, 1] = np.arange(4)[None, :] / 8
        faces[f, :, :, 2] = np.arange(4)[:, None] / 8
    cube = CubeMap(faces, min_filter=sp.NEAREST, mag_filter=sp.NEAREST)
    values = (-1.0, 0.0, 1.0)
    ties = [(x, y, z) for x in values for y in values for z in values]
    rows = [(1, 0.3, -0.6), (-1, 0.3, -0.6), (0.3, 1, -0.6), (0.3, -1, -0.6),
            (0.3, -0.6, 1), (0.3, -0.6, -1)]
    extreme = [(-3.2, 5.1, -8.4), (1e-30, 0, 0), (0, 0, 1e-30), (1e30, 1e30, 1e30),
               (1e30, -2e30, 0), (0.5, 0.5, -0.5), (1e-30, -1e-30, 1e-30)]
    directions = np.array(rows + ties + extreme, dtype=np.float32)
    ours, theirs = cube.sample(directions), gl_cube_lookup(cube, directions)
    np.testing.assert_array_equal(ours, theirs)
    assert [int(round(8 * f)) for f in ours[:6, 0]] == [0, 1, 2, 3, 4, 5]
    assert ours[6 + len(ties), 0] * 8 == 5                       # (-3.2, 5.1, -8.4): -Z


@pytest.mark.parametrize("flt, tolerance", [(sp.NEAREST, 1 / 255), (sp.LINEAR, 2 / 255)])
@pytest.mark.parametrize("seamless", [False, True])
def test_random_directions_match_llvmpipe(flt, tolerance, seamless):
    cube = random_cube(16, seed=3, min_filter=flt, mag_filter=flt, seamless=seamless)
    directions = random_directions(SIDE * SIDE, seed=4)
    excluded = near_tie(directions)
    if flt == sp.NEAREST:
        excluded |= near_texel_edge(directions, cube.size)
    difference = np.abs(cube.sample(directions) - gl_cube_lookup(cube, directions))
    bad = np.any(difference > tolerance, axis=1) & ~excluded
    print(f"filter {flt:#x} seamless {seamless}: excluded {excluded.sum()} of "
          f"{len(directions)}, max difference {difference[~excluded].max():.2e}")
    assert excluded.sum() <= 20
    assert not bad.any(), f"{bad.sum()} directions differ, e.g. {directions[bad][:5]}"


def test_seamless_corners_and_edges_match_llvmpipe():
    """Directions right at cube edges and corners, where seamless LINEAR reads texels of
    two or three faces."""
    cube = random_cube(4, seed=5, seamless=True)
    rng = np.random.default_rng(6)
    corners = np.array([(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    near_corners = (corners[:, None, :] * (1 - 0.1 * rng.random((8, 50, 3)))).reshape(-1, 3)
    edge = rng.uniform(-1, 1, size=(400, 3))
    edge[:, 0] = np.sign(edge[:, 0])
    edge[:, 1] = np.sign(edge[:, 1]) * (1 - 0.2 * rng.random(400))
    directions = np.concatenate([near_corners, edge]).astype(np.float32)
    keep = ~near_tie(directions)
    ours, theirs = cube.sample(directions), gl_cube_lookup(cube, directions)
    assert np.abs(ours - theirs)[keep].max() <= 2 / 255
    unseamed = CubeMap(cube.faces, seamless=False).sample(directions)
    assert np.abs(unseamed - theirs)[keep].max() > 0.05            # seams do matter here


def test_cube_mip_levels_match_llvmpipe():
    """textureLod with a mip chain: NEAREST_MIPMAP_NEAREST and LINEAR_MIPMAP_LINEAR at
    fractional levels read the same uploaded chain."""
    directions = random_directions(2000, seed=7)
    keep = ~near_tie(directions)
    for flt in (sp.LINEAR_MIPMAP_NEAREST, sp.LINEAR_MIPMAP_LINEAR):
        cube = random_cube(16, seed=8, min_filter=flt)
        assert len(cube.levels) == 5
        for lod in (0.7, 1.6, 2.5, 9.0):
            difference = np.abs(cube.sample(directions, lod) - gl_cube_lookup(cube, directions,
                                                                              lod))
            assert difference[keep].max() <= 2 / 255, (flt, lod)


# -- 2D textures ------------------------------------------------------------------------

def draw_both(mesh: sp.Mesh, texture: Texture2D, size: int, perspective: bool,
              hdr: bool = False):
    """(softpipe, llvmpipe) images of ``mesh`` textured by ``texture``, top row first."""
    images = []
    for ctx in both(size, size, hdr=hdr):
        if perspective:
            set_camera(ctx, (0, 0.2, 0), 60.0, far=100.0, center=(0, -0.4, -4))
        program = DECAL_GLSL if isinstance(ctx, GLContext) else DECAL
        ctx.clear(sp.COLOR_BUFFER_BIT)
        ctx.draw(mesh, program=program, textures={"decalMap": texture})
        images.append(ctx.read_pixels_float() if hdr else ctx.read_pixels())
    return images


def receding_plane() -> sp.Mesh:
    """The floor y = -1 from z = -0.5 to z = -80, 40 wide, uv repeating every 2 units."""
    positions = np.array([[-20, -1, -0.5], [20, -1, -0.5], [20, -1, -80], [-20, -1, -80]], float)
    return sp.Mesh(positions, np.array([[0, 1, 2], [0, 2, 3]]),
                   texcoords=positions[:, [0, 2]] * (0.5, -0.5))


def pattern(size: int, seed: int) -> np.ndarray:
    """A checker with a colour gradient and noise, uint8 (H, W, 4)."""
    rng = np.random.default_rng(seed)
    j, i = np.mgrid[:size, :size]
    checker = ((i // 4 + j // 4) % 2)[..., None] * 0.5
    image = np.concatenate([checker + 0.5 * i[..., None] / size,
                            checker + 0.5 * j[..., None] / size,
                            checker + 0.5 * rng.random((size, size, 1)),
                            np.ones((size, size, 1))], axis=-1)
    return np.round(image * 255).astype(np.uint8)


def covered_agreement(ours: np.ndarray, theirs: np.ndarray, tolerance: int = 2) -> float:
    """:func:`agreement` over the pixels either image covers (alpha > 0)."""
    return agreement(ours, theirs, tolerance, where=(ours[..., 3] > 0) | (theirs[..., 3] > 0))


def test_receding_plane_nearest_and_linear_match_llvmpipe():
    """Without mip levels lambda does not matter: the plane agrees within 2/255 on all
    covered pixels but a few (measured: 100.00% for both)."""
    for flt in (sp.NEAREST, sp.LINEAR):
        texture = Texture2D(pattern(64, seed=1), min_filter=flt, mag_filter=flt)
        ours, theirs = draw_both(receding_plane(), texture, 160, perspective=True)
        assert covered_agreement(ours, theirs) >= 0.99, flt


def test_receding_plane_trilinear_matches_llvmpipe():
    """LINEAR_MIPMAP_LINEAR: both take lambda from 2x2-quad differences; llvmpipe's log2
    is piecewise linear (softpipe's exact), which moves the blend between two levels:
    within 2/255 on >= 99% of covered pixels (measured 99.16%), 8/255 everywhere."""
    texture = Texture2D(pattern(64, seed=1), min_filter=sp.LINEAR_MIPMAP_LINEAR)
    ours, theirs = draw_both(receding_plane(), texture, 160, perspective=True)
    within_2 = covered_agreement(ours, theirs)
    print(f"trilinear: {100 * within_2:.2f}% of covered pixels within 2/255")
    assert covered_agreement(ours, theirs, tolerance=8) >= 0.99
    assert within_2 >= 0.99


def level_coded(min_filter: int, mag_filter: int = sp.NEAREST) -> Texture2D:
    """A 64 x 64 texture whose level k is the constant (k / 16, 0, 0, 1)."""
    texture = Texture2D(np.zeros((64, 64)), min_filter=min_filter, mag_filter=mag_filter)
    for k, level in enumerate(texture.levels):
        level[...] = (k / 16, 0.0, 0.0, 1.0)              # the store's views, written once
    return texture


def test_mip_level_choice_matches_llvmpipe():
    """NEAREST_MIPMAP_NEAREST on the receding plane: the level each pixel reads. Measured
    identical on every covered pixel (both take lambda per 2x2 quad); should one ever
    differ, it must be by one level, with softpipe's lambda (read back through
    LINEAR_MIPMAP_LINEAR of the same coded levels: red = lambda / 16) within 0.2 of a
    switch point d + 1/2 (llvmpipe's log2 is piecewise linear), on at most 1% of pixels."""
    ours, theirs = draw_both(receding_plane(), level_coded(sp.NEAREST_MIPMAP_NEAREST), 160,
                             perspective=True, hdr=True)
    lam, _ = draw_both(receding_plane(), level_coded(sp.LINEAR_MIPMAP_LINEAR), 160,
                       perspective=True, hdr=True)
    covered = ours[..., 3] > 0
    level_ours, level_gl = np.round(16 * ours[..., 0]), np.round(16 * theirs[..., 0])
    differ = covered & (level_ours != level_gl)
    print(f"mip level differs on {differ.sum()} of {covered.sum()} covered pixels "
          f"({100 * differ.sum() / covered.sum():.2f}%)")
    assert np.all(np.abs(level_ours - level_gl)[covered] <= 1)
    lam = 16 * lam[..., 0][differ]
    assert np.all(np.abs(lam - np.round(lam - 0.5) - 0.5) < 0.2)
    assert differ.sum() <= 0.01 * covered.sum()


def test_lambda_of_a_uniform_scale_matches_llvmpipe():
    """An affine mapping (the same derivatives at every pixel): at integer and
    half-integer lambda both agree exactly; in between llvmpipe's piecewise-linear
    log2 (lambda = (e + m - 1) / 2 for rho^2 = m 2^e) is at most 0.043 below log2(rho)."""
    texture = level_coded(sp.LINEAR_MIPMAP_LINEAR)
    for lam in (0.5, 1.0, 1.5, 2.0, 0.25, 1.8):
        span = 2.0 ** lam * 32 / 64                 # uv over 32 pixels of a 64-texel side
        mesh = quad(-1, -1, 1, 1, texcoords=np.array([[0, 0], [span, 0], [span, span],
                                                      [0, span]]))
        ours, theirs = draw_both(mesh, texture, 32, perspective=False, hdr=True)
        assert np.allclose(16 * ours[..., 0], lam, atol=1e-5)
        assert 0.0 <= lam - 16 * theirs[16, 16, 0] <= (1e-5 if lam * 2 % 1 == 0 else 0.044)


@pytest.mark.parametrize("flt", [sp.NEAREST, sp.LINEAR])
def test_texel_centres_of_a_magnified_checker_match_llvmpipe(flt):
    checker = (np.indices((4, 4)).sum(axis=0) % 2 * 255).astype(np.uint8)
    texture = Texture2D(checker, min_filter=flt, mag_filter=flt)
    mesh = quad(-1, -1, 1, 1, texcoords=np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float))
    ours, theirs = draw_both(mesh, texture, 64, perspective=False)
    assert pixel_difference(ours, theirs).max() <= 1
    if flt == sp.NEAREST:                         # 16 pixels per texel, centres inside
        assert np.array_equal(ours[::16, ::16, 0] // 255, checker[::-1] // 255)


@pytest.mark.parametrize("wrap", [sp.REPEAT, sp.CLAMP_TO_EDGE, sp.MIRRORED_REPEAT])
@pytest.mark.parametrize("flt", [sp.NEAREST, sp.LINEAR])
def test_wrap_modes_match_llvmpipe(wrap, flt):
    """uv from -1.3 to 2.2 on a 5 x 3 (non-power-of-two) texture."""
    image = np.random.default_rng(2).integers(0, 256, (3, 5, 4), dtype=np.uint8)
    texture = Texture2D(image, wrap_s=wrap, wrap_t=wrap, min_filter=flt, mag_filter=flt)
    uv = np.array([[-1.3, -1.3], [2.2, -1.3], [2.2, 2.2], [-1.3, 2.2]])
    ours, theirs = draw_both(quad(-1, -1, 1, 1, texcoords=uv), texture, 70, perspective=False)
    close = pixel_difference(ours, theirs) <= (0 if flt == sp.NEAREST else 2)
    assert close.mean() >= 0.995, f"{(~close).sum()} pixels differ"


def test_the_c_rule_where_llvmpipe_differs():
    """GL's switch-over point c = 1/2 for a LINEAR magnification filter and a
    NEAREST_MIPMAP_* minification filter (GL 2.1 3.8.9): at lambda = 0.3 softpipe
    magnifies (LINEAR at level 0); llvmpipe uses c = 0 (measured) and minifies there
    (NEAREST at level 0). From lambda > 1/2 on both read level 1."""
    texture = Texture2D(np.zeros((64, 64)), min_filter=sp.NEAREST_MIPMAP_NEAREST)
    texture.levels[0][..., 0] = np.arange(64) % 2                 # alternating columns
    for level in texture.levels[1:]:
        level[..., 0] = 0.25
    for lam, gl_is_nearest in ((0.3, True), (0.55, False)):
        span = 2.0 ** lam * 32 / 64
        mesh = quad(-1, -1, 1, 1, texcoords=np.array([[0, 0], [span, 0], [span, span],
                                                      [0, span]]))
        ours, theirs = draw_both(mesh, texture, 32, perspective=False, hdr=True)
        if gl_is_nearest:
            assert set(np.unique(theirs[..., 0])) == {0.0, 1.0}
            assert len(np.unique(np.round(ours[..., 0], 3))) > 2      # blended: LINEAR
        else:
            np.testing.assert_allclose(ours[..., 0], 0.25)
            np.testing.assert_allclose(theirs[..., 0], 0.25)


# -- GL_TEXTURE_LOD_BIAS ----------------------------------------------------------------

@pytest.mark.parametrize("bias", [0.0, 0.5, -0.5])
def test_receding_plane_with_a_lod_bias_matches_llvmpipe(bias):
    """texture() with GL_TEXTURE_LOD_BIAS on the trilinear receding plane: the tolerance
    of the unbiased plane (2/255 on >= 99% of covered pixels, 8/255 on >= 99%), and the
    bias visibly changes both images (so neither side can ignore it)."""
    image = pattern(64, seed=1)
    texture = Texture2D(image, min_filter=sp.LINEAR_MIPMAP_LINEAR, lod_bias=bias)
    ours, theirs = draw_both(receding_plane(), texture, 160, perspective=True)
    within_2 = covered_agreement(ours, theirs)
    print(f"bias {bias}: {100 * within_2:.2f}% of covered pixels within 2/255")
    assert within_2 >= 0.99
    assert covered_agreement(ours, theirs, tolerance=8) >= 0.99
    if bias:
        plain = Texture2D(image, min_filter=sp.LINEAR_MIPMAP_LINEAR)
        ours_plain, theirs_plain = draw_both(receding_plane(), plain, 160, perspective=True)
        assert covered_agreement(ours, ours_plain) < 0.9
        assert covered_agreement(theirs, theirs_plain) < 0.9


def test_a_lod_bias_moves_the_uniform_lambda_as_in_llvmpipe():
    """The affine quad of lambda 1 (exact in both): lambda + bias at half-integers, read
    back through level-coded LINEAR_MIPMAP_LINEAR, agree exactly."""
    span = 2.0 * 32 / 64
    mesh = quad(-1, -1, 1, 1, texcoords=np.array([[0, 0], [span, 0], [span, span],
                                                  [0, span]]))
    for bias in (0.5, -0.5, 1.5, 3.0):
        texture = level_coded(sp.LINEAR_MIPMAP_LINEAR)
        biased = Texture2D(np.zeros((64, 64)), min_filter=sp.LINEAR_MIPMAP_LINEAR,
                           lod_bias=bias)
        for mine, coded in zip(biased.levels, texture.levels, strict=True):
            mine[...] = coded
        ours, theirs = draw_both(mesh, biased, 32, perspective=False, hdr=True)
        assert np.allclose(16 * ours[..., 0], 1.0 + bias, atol=1e-5), bias
        assert np.allclose(16 * theirs[..., 0], 1.0 + bias, atol=1e-5), bias


def test_cube_textureLod_adds_the_lod_bias_as_llvmpipe():
    """textureLod's lod is lambda_base: the texture object's bias is added to it
    (GL 4.6 8.14.1), in llvmpipe as in softpipe."""
    directions = random_directions(2000, seed=9)
    keep = ~near_tie(directions)
    for bias in (0.5, -0.75):
        cube = random_cube(16, seed=8, min_filter=sp.LINEAR_MIPMAP_LINEAR, lod_bias=bias)
        plain = random_cube(16, seed=8, min_filter=sp.LINEAR_MIPMAP_LINEAR)
        for lod in (0.0, 1.3, 2.6):
            theirs = gl_cube_lookup(cube, directions, lod)
            assert np.abs(cube.sample(directions, lod) - theirs)[keep].max() <= 2 / 255
            assert np.abs(plain.sample(directions, lod + bias) - theirs)[keep].max() <= 2 / 255
            if lod + bias > 0:
                assert np.abs(plain.sample(directions, lod) - theirs)[keep].max() > 0.05
