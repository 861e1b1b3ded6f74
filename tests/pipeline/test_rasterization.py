"""Rasterization rules: watertightness (per sample, also with multisampling),
perspective-correct interpolation, clipping.

References are independent of the rasterizer: parity of ray crossings for closed
meshes, ray-plane intersection for interpolation.
"""

import numpy as np
import pytest
import trimesh

import softpipe as sp
from softpipe.pipeline.samples import SAMPLE_POSITIONS
from tests.conftest import set_camera


def counting_context(size=(256, 256), samples=1):
    """A context that counts, in the stencil buffer, the fragments each sample gets."""
    ctx = sp.Context(*size, samples=samples)
    ctx.clear_stencil(0)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.STENCIL_BUFFER_BIT)
    ctx.enable(sp.STENCIL_TEST)
    ctx.stencil_func(sp.ALWAYS, 0, 0xFF)
    ctx.stencil_op(sp.KEEP, sp.KEEP, sp.INCR)
    return ctx


def look(ctx, eye, fovy=40.0):
    """This file's camera: 0.1 to 100 in front of ``eye``, looking at the origin."""
    set_camera(ctx, eye, fovy, near=0.1, far=100.0)


def sample_rays(ctx):
    """Eye-space directions through every sample, (H, W, S, 3), rows top first: pixel
    (i, j)'s sample k at window (i + x_k, j + y_k) (the positions' table, read here in
    plain NumPy)."""
    w, h = ctx.width, ctx.height
    rays = []
    for x, y in SAMPLE_POSITIONS[ctx.samples]:
        px, py = np.meshgrid((np.arange(w) + x) / w * 2 - 1, (np.arange(h) + y) / h * 2 - 1)
        ndc = np.stack([px, py, np.ones_like(px), np.ones_like(px)], axis=-1)
        points = ndc @ np.linalg.inv(ctx.get_matrix(sp.PROJECTION)).T
        rays.append(points[..., :3] / points[..., 3:])
    return np.stack(rays, axis=2)[::-1]


def receding_plane(size: int, far_w: float) -> tuple[np.ndarray, np.ndarray]:
    """A square covering the whole ``size`` x ``size`` view that recedes from w = 1 (its
    bottom edge) to w = ``far_w`` (its top): corners in clip space, placed so that they
    land on the 1/256-pixel grid (snapping moves nothing), and their (u, v)."""
    window = np.array([[0, 0], [size, 0], [size, size], [0, size]], dtype=float)
    w = np.array([1.0, 1.0, far_w, far_w])
    ndc = window / (size / 2) - 1
    clip = np.column_stack([ndc * w[:, None], np.zeros(4), w])
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    return clip, uv


@pytest.mark.parametrize("samples", [1, 4, 16])
def test_closed_icosphere_is_watertight(samples):
    sphere = trimesh.creation.icosphere(subdivisions=6)       # 81,920 triangles
    assert len(sphere.faces) >= 80_000
    ctx = counting_context(samples=samples)
    look(ctx, (0.3, 0.2, 3.0))
    ctx.draw(sphere)
    stencil = ctx.read_samples("stencil")
    # Every ray through a closed convex surface crosses it 0 or 2 times: a crack gives 1,
    # a doubly-owned edge or vertex gives 3. With multisampling, at every sample.
    assert set(np.unique(stencil)) == {0, 2}
    # And the 2s are where the sphere is, up to the polygonal silhouette.
    rays = sample_rays(ctx)
    eye_centre = (ctx.get_matrix(sp.MODELVIEW) @ [0, 0, 0, 1])[:3]
    unit = rays / np.linalg.norm(rays, axis=-1, keepdims=True)
    distance = np.linalg.norm(np.cross(unit, eye_centre), axis=-1)  # ray to centre
    assert np.all(stencil[distance < 0.995] == 2)
    assert np.all(stencil[distance > 1.0001] == 0)


@pytest.mark.parametrize("samples", [1, 4, 8, 16])
def test_tessellated_plane_covers_every_sample_once(samples):
    n = 256
    rng = np.random.default_rng(7)
    u, v = np.meshgrid(np.linspace(-2, 2, n + 1), np.linspace(-2, 2, n + 1))
    jitter = rng.uniform(-0.3, 0.3, size=(2, n + 1, n + 1)) * (4.0 / n)
    jitter[:, [0, -1], :] = 0
    jitter[:, :, [0, -1]] = 0
    positions = np.stack([u + jitter[0], v + jitter[1], np.zeros_like(u)], axis=-1).reshape(-1, 3)
    i = np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]
    quads = np.stack([i, i + 1, i + n + 2, i + n + 1], axis=-1).reshape(-1, 4)
    triangles = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    ctx = counting_context(samples=samples)
    look(ctx, (0.3, -0.4, 1.0), fovy=60.0)
    ctx.rotate(17.0, 0, 0, 1)
    ctx.draw(sp.Mesh(positions, triangles))
    stencil = ctx.read_samples("stencil")
    assert len(triangles) == 2 * 256 * 256
    assert stencil.max() == 1
    # The plane fills the view entirely at this camera: every sample exactly once.
    assert np.all(stencil == 1)


@pytest.mark.parametrize("samples", [1, 4, 8, 16])
def test_edges_through_samples_are_owned_once(samples):
    """A 64 x 64 window tiled by a grid of 16 x 16 jittered quads whose corners lie on the
    1/16-pixel grid, where all sample positions lie: many edges pass exactly through
    samples, and the tie rule still gives each sample to exactly one triangle."""
    size, n = 64, 16
    rng = np.random.default_rng(3)
    u = np.linspace(0, size, n + 1)
    x, y = np.meshgrid(u, u)
    jitter = rng.integers(-12, 13, size=(2, n + 1, n + 1)) / 16.0
    jitter[0][:, [0, -1]] = 0
    jitter[1][[0, -1], :] = 0
    window = np.stack([x + jitter[0], y + jitter[1]], axis=-1).reshape(-1, 2)
    positions = np.column_stack([window / (size / 2) - 1, np.zeros(len(window))])
    i = np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]
    quads = np.stack([i, i + 1, i + n + 2, i + n + 1], axis=-1).reshape(-1, 4)
    split = rng.integers(0, 2, len(quads)).astype(bool)        # both diagonals
    triangles = np.concatenate([quads[~split][:, [0, 1, 2]], quads[~split][:, [0, 2, 3]],
                                quads[split][:, [0, 1, 3]], quads[split][:, [1, 2, 3]]])
    ctx = counting_context((size, size), samples)
    ctx.draw(sp.Mesh(positions, triangles))
    assert np.all(ctx.read_samples("stencil") == 1)


@sp.fragment_program(varyings={"uv": 2})
def uv_as_color(uv):
    return uv[0], uv[1], 0.0, 1.0


def texcoord_vertex(attributes, uniforms):
    clip = attributes["position"] @ uniforms["modelViewProj"].T
    return sp.VertexOutput(clip, {"uv": attributes["texcoord"]})


UV_PROGRAM = sp.Program(texcoord_vertex, uv_as_color)


def test_perspective_correct_interpolation_on_a_grazing_plane():
    """A plane receding from w = 1 to w = 400 across the view. Its corners are given in
    clip space so that they land on the 1/256-pixel grid (snapping moves nothing), and
    the reference is the ray-plane intersection: for each pixel centre (X, Y) in NDC,
    solve P0 + a (P1 - P0) + b (P2 - P0) = s (X, Y, 1) in clip (x, y, w)."""
    size = 256
    clip, uv = receding_plane(size, 400.0)
    triangles = np.array([[0, 1, 2], [0, 2, 3]])
    ctx = sp.Context(size, size, hdr=True)
    ctx.draw(sp.Mesh(clip, triangles, texcoords=uv), program=UV_PROGRAM)
    image = ctx.read_pixels_float()[::-1]                  # rows bottom first, as y
    ys, xs = np.mgrid[0:size, 0:size] + 0.5
    centre = np.stack([xs / (size / 2) - 1, ys / (size / 2) - 1], axis=-1)
    expected = np.zeros((size, size, 2))
    inside_first = xs >= ys                                # the diagonal from corner 0 to 2
    for triangle, mask in zip(triangles, (inside_first, ~inside_first), strict=True):
        p0, p1, p2 = clip[triangle][:, [0, 1, 3]]
        rhs = np.broadcast_to(-p0, (mask.sum(), 3))
        system = np.stack([np.broadcast_to(p1 - p0, (mask.sum(), 3)),
                           np.broadcast_to(p2 - p0, (mask.sum(), 3)),
                           -np.column_stack([centre[mask], np.ones(mask.sum())])], axis=-1)
        a, b, _ = np.linalg.solve(system, rhs[..., None])[..., 0].T
        t0, t1, t2 = uv[triangle]
        expected[mask] = t0 + a[:, None] * (t1 - t0) + b[:, None] * (t2 - t0)
    assert np.all(image[..., 3] == 1.0)                    # the plane covers the view
    assert np.abs(image[..., :2] - expected).max() < 1e-4


def test_triangle_crossing_the_near_plane_and_behind_the_eye_is_clipped():
    ctx = sp.Context(64, 64)
    # level, one unit above the floor
    set_camera(ctx, (0, 1, 0), 90.0, near=0.1, far=1000.0, center=(0, 1, -1))
    ctx.color(1, 0, 0)
    # A floor triangle that runs from far in front of the eye to far behind it.
    floor = sp.Mesh(np.array([[-50, 0, -50], [50, 0, -50], [0, 0, 50]], dtype=float),
                    [[0, 1, 2]])
    ctx.draw(floor)
    image = ctx.read_pixels()
    red = image[..., 0] == 255
    # Below the horizon (the lower half of the image) is floor, above is not; the
    # far plane at 1000 cuts the floor just below the horizon row.
    assert red[34:, 8:56].all()
    assert not red[:32].any()


def test_huge_coordinates_render_without_stray_pixels():
    ctx = sp.Context(64, 64)
    ctx.color(0, 1, 0)
    # A triangle with clip coordinates of 1e7 whose edge crosses the view diagonally.
    huge = sp.Mesh(np.array([[-1e7, -1e7, 0], [1e7, -1e7, 0], [-1e7, 1e7, 0]]), [[0, 1, 2]])
    ctx.draw(huge)
    green = ctx.read_pixels()[..., 1] == 255
    # The hypotenuse x + y = 0 splits the view: pixels with centres below it are covered.
    ys, xs = np.mgrid[63:-1:-1, 0:64] + 0.5
    expected = (xs / 32 - 1) + (ys / 32 - 1) < 0
    assert np.array_equal(green, expected)


@pytest.mark.parametrize("w", [0.0, -1.0, -1e-300])
def test_vertices_with_w_at_or_below_zero_are_never_divided(w):
    ctx = sp.Context(32, 32, hdr=True)
    ctx.color(1, 1, 1)
    positions = np.array([[-0.5, -0.5, 0, 1], [0.5, -0.5, 0, 1], [0.0, 0.5, 0, w]])
    ctx.draw(sp.Mesh(positions, [[0, 1, 2]]))
    image = ctx.read_pixels_float()
    assert np.all(np.isfinite(image))
    assert image[..., 0].max() <= 1.0


def draw_sphere_depth(mirror: bool, cull: int) -> float:
    """Depth at the centre of a culled unit sphere seen from z = 3, optionally drawn
    through the mirror matrix scale(1, -1, 1)."""
    ctx = sp.Context(64, 64)
    ctx.clear(sp.DEPTH_BUFFER_BIT)
    ctx.enable(sp.DEPTH_TEST)
    ctx.enable(sp.CULL_FACE)
    ctx.cull_face(cull)
    look(ctx, (0, 0, 3))
    if mirror:
        ctx.scale(1.0, -1.0, 1.0)
    ctx.draw(trimesh.creation.icosphere(subdivisions=3))
    return float(ctx.read_depth()[32, 32])


def test_a_mirror_matrix_flips_facing_so_the_culled_side_swaps():
    near_side = draw_sphere_depth(mirror=False, cull=sp.BACK)
    # Through scale(1, -1, 1) the front faces wind clockwise on screen: BACK culling now
    # removes the near hemisphere and the far one shows (the lecture's warning) ...
    assert draw_sphere_depth(mirror=True, cull=sp.BACK) > near_side + 0.01
    # ... and culling FRONT faces for the reflected pass restores the near side.
    assert draw_sphere_depth(mirror=True, cull=sp.FRONT) == pytest.approx(near_side, abs=1e-6)


def test_degenerate_triangles_draw_nothing_and_stay_finite():
    ctx = sp.Context(32, 32, hdr=True)
    ctx.color(1, 1, 1)
    positions = np.array([[0, 0, 0], [0, 0, 0], [0, 0, 0],           # a point
                          [-1, -1, 0], [0, 0, 0], [1, 1, 0],         # collinear
                          [-0.5, 0, 0], [0.5, 0, 0], [-0.5, 0, 0]])  # repeated vertex
    ctx.draw(sp.Mesh(positions, np.arange(9).reshape(3, 3)))
    assert not ctx.read_pixels_float().any()


@pytest.mark.parametrize("scale", [2.0**-100, 2.0**100])
def test_tiny_and_huge_scenes_render_the_same_image(scale):
    """Scaling a whole perspective scene (and its near/far planes) by 2^-100 (8e-31) or
    2^100 (1e30) changes nothing: powers of two scale exactly, so any difference would
    be an underflow or overflow."""
    images = []
    for s in (1.0, scale):
        ctx = sp.Context(48, 48)
        ctx.matrix_mode(sp.PROJECTION)
        ctx.frustum(-s, s, -s, s, 1.0 * s, 10.0 * s)
        ctx.matrix_mode(sp.MODELVIEW)
        ctx.color(0.2, 0.9, 0.4)
        positions = np.array([[-2, -1.5, -3], [1.5, -2, -4], [0.5, 2, -5]]) * s
        ctx.draw(sp.Mesh(positions, [[0, 1, 2]]))
        images.append(ctx.read_pixels())
    assert images[0][..., 3].sum() > 0
    assert np.array_equal(images[0], images[1])


def test_images_do_not_depend_on_the_thread_count():
    import numba
    images = []
    for threads in (1, numba.config.NUMBA_NUM_THREADS):
        numba.set_num_threads(threads)
        try:
            ctx = sp.Context(200, 150)
            ctx.enable(sp.DEPTH_TEST)
            ctx.enable(sp.BLEND)
            ctx.blend_func(sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA)
            ctx.enable(sp.LIGHTING)
            ctx.enable(sp.LIGHT0)
            ctx.material(sp.FRONT, sp.DIFFUSE, (0.8, 0.3, 0.2, 0.5))
            look(ctx, (0.5, 0.4, 2.5))
            ctx.draw(trimesh.creation.icosphere(subdivisions=4))
            images.append(ctx.read_pixels())
        finally:
            numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert np.array_equal(images[0], images[1])


@sp.fragment_program(varyings={"uv": 2}, derivatives=("uv",))
def uv_slopes_as_color(uv, uv_dx, uv_dy):
    return uv_dx[0], uv_dx[1], uv_dy[0], uv_dy[1]


def test_derivatives_are_2x2_quad_differences_on_a_receding_plane():
    """dFdx/dFdy of a perspective-correct varying are the differences across the pixel's
    2x2 quad (as GPUs compute them), against the ray-plane solution at those centres."""
    size = 64
    clip, uv = receding_plane(size, 50.0)
    ctx = sp.Context(size, size, hdr=True)
    program = sp.Program(texcoord_vertex, uv_slopes_as_color)
    ctx.draw(sp.Mesh(clip, [[0, 1, 2], [0, 2, 3]], texcoords=uv), program=program)
    image = ctx.read_pixels_float()[::-1].astype(np.float64)

    def exact_uv(x, y, triangle):
        """uv at window point (x, y) on the plane of one triangle of the quad: the ray
        through it meets the plane in clip space (x, y, w) at p0 + a e1 + b e2."""
        centre = np.array([x / (size / 2) - 1, y / (size / 2) - 1, 1.0])
        p0, p1, p2 = clip[triangle][:, [0, 1, 3]]
        a, b, _ = np.linalg.solve(np.column_stack([p1 - p0, p2 - p0, -centre]), -p0)
        t0, t1, t2 = uv[triangle]
        return t0 + a * (t1 - t0) + b * (t2 - t0)

    for y, x in [(3, 5), (20, 41), (50, 10), (60, 21), (28, 35)]:  # quads off the diagonal
        triangle = [0, 1, 2] if x >= y else [0, 2, 3]
        bx, by = x - x % 2 + 0.5, y - y % 2 + 0.5                   # the quad's base centre
        base = exact_uv(bx, by, triangle)
        dx = exact_uv(bx + 1, by, triangle) - base
        dy = exact_uv(bx, by + 1, triangle) - base
        expected = np.array([dx[0], dx[1], dy[0], dy[1]])
        assert np.allclose(image[y, x], expected, rtol=1e-5, atol=1e-7), (x, y)
        assert np.array_equal(image[y, x], image[y - y % 2, x - x % 2])  # one per quad
