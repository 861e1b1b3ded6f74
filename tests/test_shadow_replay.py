"""The projected-shadow replay (softpipe/lecture/shadow.py): the listing's order against the
text's, the stencil-clipped once-per-pixel shadow, the footprint against segment-mesh
intersection, a light sweep through the occluder's height, and llvmpipe."""

import numpy as np
import pytest

import softpipe as sp
from softpipe import transforms
from softpipe.lecture import shadow
from tests.conftest import agreement, shadow_coverage, shadow_replay, unproject

SIZE = (200, 150)
SHADOW_BLACK = np.array([0, 0, 0, 128])          # SHADOW_RGBA through the 8-bit buffer


def render(order, size=SIZE, light=shadow.LIGHT_POSITION, context_type=sp.Context):
    return shadow_replay(order, size, light, context_type)


def coverage(draw, size=SIZE, light=shadow.LIGHT_POSITION):
    """Pixels one part of the scene covers alone (no depth test)."""
    return shadow_coverage(draw, size, light)


def jet_alone(ctx, light):
    ctx.push_matrix()
    ctx.rotate(shadow.X_ROT, 1, 0, 0)
    ctx.rotate(shadow.Y_ROT, 0, 1, 0)
    shadow.DrawJet(ctx, False)
    ctx.pop_matrix()


def test_the_listings_order_paints_the_shadow_over_the_jet_and_the_texts_does_not():
    listing = render(shadow.render_scene).read_pixels()
    text = render(shadow.render_scene_text_order).read_pixels()
    jet = coverage(jet_alone)
    shade = coverage(shadow._draw_shadow)
    overlap = jet & shade
    assert overlap.sum() > 20                      # this camera shows the difference
    assert np.all(listing[overlap] == [0, 0, 0, 128])
    assert not np.any(np.all(text[overlap] == [0, 0, 0, 128], axis=-1))
    same = ~overlap
    assert np.array_equal(listing[same], text[same])


def test_the_shadow_done_right_stays_on_the_ground_and_darkens_once():
    ctx = sp.Context(*SIZE)
    shadow.set_up_view(ctx)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    shadow.DrawGround(ctx)
    ground_colour = ctx.read_pixels()[SIZE[1] - 5, SIZE[0] // 2]
    ground = coverage(lambda c, light: shadow.DrawGround(c))
    image = render(shadow.render_scene_done_right).read_pixels()
    jet = coverage(jet_alone)
    shade = coverage(shadow._draw_shadow) & ground & ~jet
    assert shade.sum() > 500
    # once per pixel: every shadowed ground pixel is the ground blended once at alpha 0.5
    expected = np.rint(ground_colour[:3] * 0.5).astype(int)
    assert np.abs(image[shade][:, :3].astype(int) - expected).max() <= 1
    # and nothing is darkened off the ground, where the unclipped shadow would fall
    sky = render(lambda c, light: c.clear(sp.COLOR_BUFFER_BIT)).read_pixels()
    off_ground = ~ground & ~coverage(shadow._draw_lit_jet_and_light)
    assert np.array_equal(image[off_ground], sky[off_ground])


def segment_hits_mesh(starts, end, triangles, chunk=1024):
    """For each start point, does the segment start -> end cross any triangle?
    Moller-Trumbore, vectorized over starts and triangles (float64)."""
    v0 = triangles[:, 0]
    e1, e2 = triangles[:, 1] - v0, triangles[:, 2] - v0
    hit = np.zeros(len(starts), dtype=bool)
    for i in range(0, len(starts), chunk):
        o = starts[i:i + chunk, None, :]
        d = end - starts[i:i + chunk, None, :]                    # t in (0, 1) on the segment
        p = np.cross(d, e2)
        det = np.einsum("ijk,jk->ij", p, e1)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = o - v0
            u = np.einsum("ijk,ijk->ij", s, p) * inv
            q = np.cross(s, e1)
            v = np.einsum("ijk,ijk->ij", d, q) * inv
            t = np.einsum("jk,ijk->ij", e2, q) * inv
        inside = (np.abs(det) > 1e-12) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9) & (t < 1)
        hit[i:i + chunk] = inside.any(axis=1)
    return hit


@pytest.mark.slow                   # 512 x 512, a segment-mesh test per ground pixel
def test_the_shadow_footprint_matches_segment_mesh_intersection():
    size = (512, 512)
    ctx = sp.Context(*size)
    shadow.set_up_view(ctx)
    ground = coverage(lambda c, light: shadow.DrawGround(c), size)
    footprint = coverage(shadow._draw_shadow, size) & ground
    # the exact reference: for each ground pixel centre, the ground point it sees, and
    # whether the segment from it to the light crosses the jet
    matrix = ctx.get_matrix(sp.PROJECTION) @ ctx.get_matrix(sp.MODELVIEW)
    rows, cols = np.nonzero(ground)
    near = unproject(matrix, *size, ndc_z=-1.0)[::-1][rows, cols]
    far = unproject(matrix, *size)[::-1][rows, cols]
    points = near + (-near[:, 1] / (far[:, 1] - near[:, 1]))[:, None] * (far - near)
    model = transforms.rotation(shadow.X_ROT, 1, 0, 0) @ transforms.rotation(shadow.Y_ROT, 0, 1, 0)
    jet = shadow.jet_mesh()
    world = (np.column_stack([jet.positions, np.ones(len(jet.positions))]) @ model.T)[:, :3]
    # only segments that pass the jet's bounding sphere can hit it
    light = shadow.LIGHT_POSITION[:3]
    centre = (world.min(axis=0) + world.max(axis=0)) / 2
    radius = np.linalg.norm(world - centre, axis=1).max()
    along = points - light
    t = np.clip(((centre - light) @ along.T) / np.einsum("ij,ij->i", along, along), 0, 1)
    near_jet = np.linalg.norm(light + t[:, None] * along - centre, axis=1) <= radius
    reference = np.zeros(size[::-1], dtype=bool)
    reference[rows[near_jet], cols[near_jet]] = segment_hits_mesh(
        points[near_jet], light, world[jet.triangles])
    union = (reference | footprint).sum()
    iou = (reference & footprint).sum() / union
    assert union > 5000
    assert iou >= 0.99, iou


@pytest.mark.parametrize("height", [60.0, 48.0, 45.0, 40.0, 20.0])
def test_a_light_at_and_below_the_jets_height_gives_no_stray_triangles(height):
    light = np.array([-20.0, height, -10.0, 1.0])
    image = render(shadow.render_scene_done_right, light=light).read_pixels()
    ground = coverage(lambda c, lt: shadow.DrawGround(c))
    sky = render(lambda c, lt: c.clear(sp.COLOR_BUFFER_BIT)).read_pixels()
    others = coverage(lambda c, lt: shadow._draw_lit_jet_and_light(c, lt), light=light)
    off_ground = ~ground & ~others
    assert np.array_equal(image[off_ground], sky[off_ground])


@pytest.mark.parametrize("order", ["listing", "text", "right"])
def test_the_shadow_replays_agree_with_llvmpipe(order, gl_twin):
    theirs = render(shadow.ORDERS[order], context_type=gl_twin).read_pixels()
    ours = render(shadow.ORDERS[order]).read_pixels()
    assert agreement(ours, theirs) >= 0.995


def test_a_figure_callable_draws_the_lit_jet_and_the_shadow_still_comes_from_the_model():
    """``figure`` replaces DrawJet(FALSE) only: drawing the jet through it gives the
    listing's image exactly, and it is called once, with lighting on."""
    def render(figure):
        ctx = sp.Context(96, 64)
        shadow.set_up_view(ctx)
        shadow.render_scene(ctx, model=shadow.jet_mesh(), figure=figure)
        return ctx.read_pixels()
    calls = []

    def figure(ctx):
        calls.append(ctx.is_enabled(sp.LIGHTING))
        ctx.draw(shadow.jet_mesh())
    assert np.array_equal(render(figure), render(None))
    assert calls == [True]


def test_a_figure_that_is_not_callable_is_refused():
    with pytest.raises(TypeError, match="figure"):
        shadow.render_scene(sp.Context(32, 24), figure=3)
