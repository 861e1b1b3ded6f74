"""The golden scenes of the GL rules the techniques rest on (coverage, clipping, depth,
stencil, blend) and of the two stencil listings: each builds, renders, shows its effect
(checked against facts computed here, not by the renderer), survives a bundle round
trip, and the recorded listings draw exactly what the listings draw."""

from functools import cache

import numpy as np
import pytest

import softpipe as sp
from softpipe.lecture import mirror, shadow
from softpipe.oracle.bundle import export_scene, load_scene
from softpipe.oracle.record import Recorder, recorded_scene
from softpipe.oracle.replay import render
from softpipe.oracle.scenes import SCENES, fragment_ops, listings, rasterization
from softpipe.shapes import ground_square
from softpipe.transforms import rotation
from tests.conftest import require_gl

MINE = [name for name, make in SCENES.items()
        if make.__module__.rsplit(".", 1)[-1] in ("rasterization", "fragment_ops", "listings")]


@cache
def picture(name: str) -> np.ndarray:
    """The scene's RGB8, row 0 at the bottom (window y), as int."""
    return render(SCENES[name]()).rgb8[::-1].astype(int)


def near(pixels, rgb, tolerance=1):
    """Each pixel within ``tolerance`` of ``rgb`` per channel (an interpolated constant
    colour rounds either way)."""
    return np.all(np.abs(np.asarray(pixels) - rgb) <= tolerance, axis=-1)


def centres(size=rasterization.SIZE):
    y, x = np.mgrid[0:size, 0:size] + 0.5
    return x, y


def edge(a, b, x, y):
    """The edge function of a -> b at (x, y): > 0 left of it."""
    return (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])


def inside_counts(corners, closed: bool):
    """How many triangles (counter-clockwise) hold each pixel centre, edges in or out."""
    x, y = centres()
    count = np.zeros(x.shape, int)
    for a, b, c in corners:
        e = [edge(a, b, x, y), edge(b, c, x, y), edge(c, a, x, y)]
        count += np.all([v >= 0 if closed else v > 0 for v in e], axis=0)
    return count


def test_my_scenes_are_registered_and_small():
    assert len(MINE) == 19
    for name in MINE:
        scene = SCENES[name]()
        assert scene.name == name and 64 <= scene.width <= 128 and 64 <= scene.height <= 128
        assert scene.description and scene.probes
        assert picture(name).shape == (scene.height, scene.width, 3)


def test_fan_covers_every_inside_centre_exactly_once():
    image = picture("coverage-fan")
    corners = rasterization.fan_corners()
    closed, open_ = inside_counts(corners, True), inside_counts(corners, False)
    # strictly inside the union: within some closed triangle, off the outer boundary
    outer = [(t[1], t[2]) for t in corners]
    x, y = centres()
    on_outer = np.any([(edge(a, b, x, y) == 0) & (closed > 0) for a, b in outer], axis=0)
    inside = (closed > 0) & ~on_outer
    orange, blue = np.array([128, 64, 0]), np.array([0, 64, 128])
    once = (np.all(np.abs(image - orange) <= 1, axis=2)     # 0.5 interpolated: 127 or 128
            | np.all(np.abs(image - blue) <= 1, axis=2))
    assert inside.sum() > 4000
    assert once[inside].all()
    ties = inside & (open_ == 0)                     # centres on a spoke or the hub
    assert ties.sum() > 200 and once[ties].all()
    assert near(image[~(closed > 0)], 0).all()


def test_tie_grid_follows_the_bottom_left_rule():
    image = picture("coverage-tie-grid")
    o, cell, n = rasterization.GRID_ORIGIN, rasterization.GRID_CELL, rasterization.GRID_CELLS
    lower, upper = np.array([153, 51, 0]), np.array([0, 51, 153])
    row, column = np.mgrid[0:rasterization.SIZE, 0:rasterization.SIZE]
    # softpipe's documented rule (setup.TIE_RULE, GL's window y up): a centre on an edge
    # belongs to the triangle whose left or bottom edge it is: a cell's left column and
    # bottom row, and the diagonal to the lower-right triangle (whose left edge it is)
    assert o == 0.5                                       # edges on centres: exact integers
    i, j = column // cell, row // cell
    expected_lower = column % cell >= row % cell
    covered = (i >= 0) & (i < n) & (j >= 0) & (j < n)
    assert near(image[~covered], 0).all()
    assert covered.sum() == (n * cell) ** 2                 # 88 x 88: columns/rows 0..87
    assert near(image[covered & expected_lower], lower).all()
    assert near(image[covered & ~expected_lower], upper).all()


def test_slivers_light_exactly_their_centres_and_degenerates_none():
    image = picture("coverage-slivers")
    assert (image[..., 2] == 0).all()                      # no degenerate fragment
    corners = np.rint(rasterization.sliver_corners() * 256) / 256   # 8 sub-pixel bits
    strictly = inside_counts(corners, False) > 0
    lit = image[..., 0] > 0
    assert strictly.sum() > 60 and lit[strictly].all()
    assert (lit & ~(inside_counts(corners, True) > 0)).sum() == 0


def test_external_triangle_fills_above_its_w_positive_edge():
    image = picture("clip-w-negative")
    mesh = rasterization.external_triangle()
    row = (mesh.positions[0, 1] + 1) * 48                  # window y of the w > 0 edge
    background = near(image, 26)
    assert background[: int(row)].all()                    # below the w > 0 edge: nothing
    # above it everything, a few rows up (the edges toward the w < 0 corner leave the
    # screen through the bottom corners)
    assert not background[int(row) + 5:].any()
    # the colours: red to green along the w > 0 edge, some of the w < 0 corner's blue
    # toward the top
    top, low = image[-1, 48], image[int(row) + 6]
    assert top[2] > 40 and low[20, 0] > low[76, 0] + 60 and low[76, 1] > low[20, 1] + 60


def test_near_plane_triangle_reaches_the_bottom_edge():
    image = picture("clip-near-plane")
    sky = np.array([51, 77, 128])
    assert (np.abs(image[0] - sky).sum(axis=1) > 30).all()   # the bottom row is covered
    assert image[0, :, 2].mean() > 100                       # by the bluish near corner


def test_guard_band_edge_is_watertight():
    image = picture("clip-guard-band")
    x, y = centres()
    lower, upper = near(image, [153, 77, 0]), near(image, [0, 77, 153])
    assert (lower | upper).all()
    assert np.array_equal(upper, y - x > 7)       # the diagonal: the lower's left edge


def test_depth_equal_ties():
    image = picture("depth-equal-ties")
    assert near(image[:, :48], 128).all()
    assert near(image[:, 48:], [0, 255, 0]).all()


def test_depth_mask_and_range():
    image = picture("depth-mask-range")
    band = image[40]                                       # inside every far quad
    assert near(band[6:28], [255, 230, 0]).all()
    assert near(band[37:59], [0, 77, 255]).all()
    assert near(band[68:90], [255, 0, 255]).all()


def test_polygon_offset():
    image = picture("polygon-offset")
    assert near(image[12:84, 10:42], [255, 26, 26]).all()
    assert near(image[12:84, 54:86], 128).all()


def test_stencil_mirror_ops_mask_is_the_octagon():
    image = picture("stencil-mirror-ops")
    mesh = fragment_ops.octagon(48.0, 48.0, 38.0)
    corners = mesh.positions[mesh.triangles][..., :2]
    inside, outside = inside_counts(corners, False) > 0, inside_counts(corners, True) == 0
    assert inside.sum() > 4000
    assert near(image[inside], [230, 51, 26]).all()
    assert near(image[outside], [26, 51, 153]).all()


def test_stencil_shadow_is_blended_once_with_the_stencil():
    image = picture("stencil-shadow-once")
    ground, once = np.array([77, 204, 77]), np.rint(np.array([77, 204, 77]) * 0.5)
    twice = np.rint(np.rint(np.array([77, 204, 77]) * 0.5) * 0.5)
    overlap_row = 48                                        # both cover x0+9..x0+19
    for x0, expected in ((2, once), (34, once), (66, twice)):
        assert np.abs(image[overlap_row, x0 + 13] - expected).max() <= 1
        assert np.abs(image[20, x0 + 3] - once).max() <= 1  # one triangle only
    assert near(image[:, 31], ground).all()


def test_stencil_write_mask():
    image = picture("stencil-write-mask")
    assert near(image[60:, :48], [230, 51, 26]).all()
    assert near(image[:40, :48], [26, 204, 51]).all()
    assert near(image[:, 50:], 0).all()                     # no blue: 0x0F != 0xFF


def test_blend_factors():
    image = picture("blend-factors").astype(float) / 255
    grey = 0.9
    red = np.array([1, 0, 0]) * 0.6 + grey * 0.4
    assert np.abs(image[40, 10] - red).max() <= 1 / 255
    assert np.abs(image[50, 30] - (np.array([0, 0, 1]) * 0.4 + red * 0.6)).max() <= 2 / 255
    assert np.abs(image[50, 75] - [0.6, 0.4, 0.5]).max() <= 1 / 255


DIRECT = {
    "mirror-floor": listings.mirror_listing(),
    "mirror-tilted": listings.mirror_listing(mirror.TILTED_MIRROR),
    "mirror-culled": listings.mirror_listing(culling=True),
    "shadow-listing-order": listings.shadow_listing(),
    "shadow-done-right": listings.shadow_listing(shadow.render_scene_done_right),
    "shadow-light-level": listings.shadow_listing(shadow.render_scene_done_right,
                                                  np.array(listings.LEVEL_LIGHT)),
}


@pytest.mark.parametrize("name", sorted(DIRECT))
def test_recorded_listing_draws_what_the_listing_draws(name):
    ctx = sp.Context(listings.WIDTH, listings.HEIGHT)
    DIRECT[name](ctx)
    ctx.finish()
    assert np.array_equal(render(SCENES[name]()).rgba32f, ctx.read_pixels_float())


def test_listing_scenes_show_their_effect():
    floor = picture("mirror-floor")
    # the reflection is inside the floor: under the figure, red-tinted and not the clear
    assert picture("mirror-floor")[10:30, 55:75].std() > 5
    assert not np.array_equal(floor, picture("mirror-tilted"))
    assert np.array_equal(floor, picture("mirror-culled"))
    # the listing's opaque shadow is black, the done-right one half-dark ground
    assert (np.all(picture("shadow-listing-order") == 0, axis=2)).sum() > 500
    right = picture("shadow-done-right")
    assert (np.all(np.abs(right - [45, 77, 38]) <= 3, axis=2)).sum() > 300
    # the level light: some jet vertices lie above it (w <= 0 under the shadow matrix)
    turned = shadow.jet_mesh().positions @ (rotation(20, 1, 0, 0)
                                            @ rotation(35, 0, 1, 0))[:3, :3].T
    assert (turned[:, 1] > listings.LEVEL_LIGHT[1]).sum() > 100
    level = picture("shadow-light-level")
    assert (np.all(np.abs(level - [45, 77, 38]) <= 3, axis=2)).sum() > 1500


def test_recorder_names_enumerants_by_position_and_refuses_reads():
    recorder = Recorder(64, 64)
    recorder.enable(sp.LIGHT0)
    recorder.clear(sp.COLOR_BUFFER_BIT | sp.STENCIL_BUFFER_BIT)
    recorder.stencil_op(sp.ZERO, sp.KEEP, sp.INCR)
    recorder.blend_func(sp.ONE, sp.ZERO)
    recorder.color_ub(255, 128, 0)
    assert recorder.calls == [("enable", "LIGHT0"),
                              ("clear", "COLOR_BUFFER_BIT|STENCIL_BUFFER_BIT"),
                              ("stencil_op", "ZERO", "KEEP", "INCR"),
                              ("blend_func", "ONE", "ZERO"),
                              ("color", 1.0, 128 / 255, 0.0, 1.0)]
    with pytest.raises(AttributeError, match="read_pixels"):
        recorder.read_pixels()
    with pytest.raises(ValueError, match="stencil_op"):
        recorder.stencil_op(sp.LESS, sp.KEEP, sp.KEEP)


def test_recorder_gives_equal_meshes_one_name():
    square = ground_square(1.0)
    scene = recorded_scene("twice", "x", ("x",), 64, 64, lambda ctx: [
        ctx.draw(square), ctx.draw(sp.Mesh(square.positions, square.triangles,
                                           normals=square.normals))])
    assert list(scene.meshes) == ["mesh-0"] and len(scene.draws) == 2


@pytest.mark.parametrize("name", MINE)
def test_bundle_round_trip_is_bit_identical(name, tmp_path):
    scene = SCENES[name]()
    export_scene(scene, tmp_path / name)
    loaded, reference = load_scene(tmp_path / name)
    again = render(loaded).rgba32f
    assert np.array_equal(again, reference.rgba32f)
    assert np.array_equal(again, render(scene).rgba32f)


@pytest.mark.parametrize("name", MINE)
def test_gl_twin_agrees(name):
    require_gl()
    from softpipe.gl import GLDevice
    gl = render(SCENES[name](), device=GLDevice).rgb8.astype(int)
    difference = np.abs(gl - picture(name)[::-1]).max(axis=2)
    assert (difference > 2).sum() <= 2
