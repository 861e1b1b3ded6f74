"""Pixel history (Context.trace_pixels / pixel_history) on the planar-mirror replay and
on small scenes: which fragments are listed, with what test outcomes and colours."""


import numpy as np
import pytest

import softpipe as sp
from softpipe.lecture import mirror
from softpipe.pipeline.clip import clip_triangles
from softpipe.pipeline.fragment_ops import to_unorm8
from softpipe.teaching import ClearEvent, FragmentEvent
from tests.conftest import mirror_part, mirror_replay

SIZE = (160, 120)
FLOOR_STENCIL, REFLECTED, BLENDED_FLOOR, OBJECT = 1, 2, 3, 4
"""Call indices of the listing's draws when tracing starts before its clear (call 0)."""


def covered(draw, reflected=False):
    """Pixels (top row first) that one scene function covers alone under the camera."""
    return mirror_part(draw, SIZE, reflected=reflected).read_depth() < 1.0


def sample(mask, count=4):
    """``count`` pixels of a region (top-row-first mask) as GL (x, y), spread over it."""
    rows, cols = np.nonzero(mask)
    picks = np.linspace(0, len(rows) - 1, count).round().astype(int)
    return [(int(cols[i]), SIZE[1] - 1 - int(rows[i])) for i in picks]


@pytest.fixture(scope="module")
def traced_mirror():
    floor = covered(mirror.drawFloor)
    reflection = covered(mirror.drawNinja, reflected=True)
    ninja = covered(mirror.drawNinja)
    regions = {
        "background": ~floor & ~reflection & ~ninja,
        "outside the floor": ~floor & reflection & ~ninja,
        "floor only": floor & ~reflection & ~ninja,
        "reflection": floor & reflection & ~ninja,
        "object": floor & ninja,
        "object off the floor": ~floor & ninja,
    }
    pixels = {name: sample(mask) for name, mask in regions.items()}
    ctx = sp.Context(*SIZE)
    ctx.trace_pixels([p for group in pixels.values() for p in group])
    return mirror_replay(ctx), pixels, reflection


def calls(history):
    """The call index of each event."""
    return [event.call.index for event in history]


def test_the_listing_calls_carry_their_state(traced_mirror):
    ctx, pixels, _ = traced_mirror
    events = [e for group in pixels.values() for p in group for e in ctx.pixel_history(*p)]
    state = {event.call.index: event.call.state for event in events}
    assert events[0].call.name == "clear" and sorted(state) == list(range(5))
    assert state[FLOOR_STENCIL]["color_mask"] == (False,) * 4
    assert state[FLOOR_STENCIL]["stencil_func"] == "ALWAYS"
    assert state[FLOOR_STENCIL]["stencil_op"] == ("REPLACE",) * 3
    assert state[REFLECTED]["stencil_func"] == "EQUAL" and state[REFLECTED]["stencil_ref"] == 1
    assert state[REFLECTED]["depth_test"] and not state[REFLECTED]["blend"]
    assert state[BLENDED_FLOOR]["blend"] and not state[BLENDED_FLOOR]["stencil_test"]
    assert state[BLENDED_FLOOR]["blend_func"] == ("SRC_ALPHA", "ONE_MINUS_SRC_ALPHA") * 2
    assert not state[OBJECT]["blend"] and not state[OBJECT]["stencil_test"]


def test_every_history_ends_in_the_pixel_colour(traced_mirror):
    ctx, pixels, _ = traced_mirror
    image = ctx.read_pixels()
    for group in pixels.values():
        for x, y in group:
            history = ctx.pixel_history(x, y)
            assert history.final_color == tuple(image[SIZE[1] - 1 - y, x]), (x, y)
            assert isinstance(history[0], ClearEvent) and calls(history)[0] == 0
            for before, after in zip(history, history[1:], strict=False):
                assert after.color_before == before.color_after


def test_background_pixels_have_only_the_clear(traced_mirror):
    ctx, pixels, _ = traced_mirror
    for x, y in pixels["background"]:
        assert calls(ctx.pixel_history(x, y)) == [0]


def test_outside_the_floor_the_reflection_fails_the_stencil_test(traced_mirror):
    ctx, pixels, _ = traced_mirror
    for x, y in pixels["outside the floor"]:
        history = ctx.pixel_history(x, y)
        assert set(calls(history)) == {0, REFLECTED}
        for event in history[1:]:
            assert event.stencil_before == 0 and event.stencil_passed is False
            assert event.depth_passed is None and event.color_after == event.color_before


def test_off_the_floor_the_object_is_drawn_over_the_clear(traced_mirror):
    ctx, pixels, _ = traced_mirror
    for x, y in pixels["object off the floor"]:
        history = ctx.pixel_history(x, y)
        assert set(calls(history)) <= {0, REFLECTED, OBJECT} and calls(history)[-1] == OBJECT
        assert all(e.stencil_passed is False for e in history if e.call.index == REFLECTED)
        assert history[calls(history).index(OBJECT)].depth_passed is True


def floor_stencil_write(event):
    """The first pass's fragment: stencil ALWAYS passing, 0 -> 1, colour masked."""
    assert event.call.index == FLOOR_STENCIL
    assert event.stencil_passed is True and (event.stencil_before, event.stencil_after) == (0, 1)
    assert event.depth_passed is None and event.color_after == event.color_before


def blended_floor(event):
    """GL's SRC_ALPHA / ONE_MINUS_SRC_ALPHA on the 8-bit destination."""
    assert event.call.index == BLENDED_FLOOR and event.depth_passed is True
    src = np.clip(event.program_color, 0.0, 1.0)
    dst = np.array(event.color_before) / 255.0
    expected = tuple(int(to_unorm8(c)) for c in src * src[3] + dst * (1.0 - src[3]))
    assert event.color_after == expected


@pytest.mark.parametrize("region", ["floor only", "reflection", "object"])
def test_floor_pixels_list_exactly_the_listing(traced_mirror, region):
    ctx, pixels, reflection = traced_mirror
    for x, y in pixels[region]:
        history = ctx.pixel_history(x, y)
        order = calls(history)
        assert order == sorted(order)
        floor_stencil_write(history[order.index(FLOOR_STENCIL)])
        assert order.count(FLOOR_STENCIL) == order.count(BLENDED_FLOOR) == 1
        reflected = [e for e in history if e.call.index == REFLECTED]
        assert (len(reflected) > 0) == reflection[SIZE[1] - 1 - y, x]
        assert (len(reflected) > 0) == (region != "floor only") or region == "object"
        for event in reflected:
            assert event.stencil_before == 1 and event.stencil_passed is True
            assert event.stencil_after == 1
        if reflected:
            assert reflected[0].depth_passed is True
        blended_floor(history[order.index(BLENDED_FLOOR)])
        objects = [e for e in history if e.call.index == OBJECT]
        assert (len(objects) > 0) == (region == "object")
        if objects:
            assert objects[0].depth_passed is True     # in front of the floor
            written = [e for e in objects if e.depth_passed]
            assert written[-1].color_after == history.final_color


def test_tracing_does_not_change_the_frame(traced_mirror):
    ctx, _, _ = traced_mirror
    plain = mirror_replay(sp.Context(*SIZE))
    assert np.array_equal(ctx.read_pixels(), plain.read_pixels())
    assert np.array_equal(ctx.read_depth(), plain.read_depth())
    assert np.array_equal(ctx.read_stencil(), plain.read_stencil())


def test_history_prints_as_a_table_and_converts_to_plain_data(traced_mirror):
    ctx, pixels, _ = traced_mirror
    history = ctx.pixel_history(*pixels["reflection"][0])
    text = str(history)
    assert "GL window coordinates" in text and "clear(COLOR_BUFFER_BIT" in text
    assert "stencil EQUAL ref 1" in text and "blend SRC_ALPHA ONE_MINUS_SRC_ALPHA" in text
    assert len(text.splitlines()) >= len(history) + 4
    data = history.as_dicts()
    assert data[0]["kind"] == "ClearEvent" and data[1]["kind"] == "FragmentEvent"
    assert data[1]["call"]["state"]["stencil_func"] == "ALWAYS"


def test_history_shows_as_html_with_a_swatch_per_colour(traced_mirror):
    ctx, pixels, _ = traced_mirror
    history = ctx.pixel_history(*pixels["reflection"][0])
    html = history._repr_html_()
    calls = {event.call.index for event in history}
    draws = {event.call.index for event in history if isinstance(event, FragmentEvent)}
    assert html.count("<tr>") == len(history) + len(calls) + len(draws)   # + headers
    assert html.count("<span") == 1 + len(history) + sum(
        isinstance(event, FragmentEvent) for event in history)      # + the final colour's
    for event in history:
        r, g, b = event.color_after[:3]
        assert f"background:#{r:02x}{g:02x}{b:02x}" in html
        assert f"call {event.call.index}: " in html
    assert repr(history) == str(history)                           # the table, not a list


def test_history_html_escapes_labels_and_clamps_float_swatches():
    ctx = sp.Context(4, 4, hdr=True)
    ctx.trace_pixels([(1, 1)])
    ctx.color(2.0, 0.5, -1.0)
    ctx.draw(triangles(WHOLE), label="<b>&")
    html = ctx.pixel_history(1, 1)._repr_html_()
    assert "draw &lt;b&gt;&amp;" in html and "<b>" not in html
    assert html.count("background:#ff8000") == 3     # program colour, colour after, final


# -- small scenes -----------------------------------------------------------------------
def flat_context(size=(16, 16)):
    """Identity matrices: clip = object coordinates, no lighting, depth test LESS."""
    ctx = sp.Context(*size)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.enable(sp.DEPTH_TEST)
    return ctx


def triangles(*corners, colors=None):
    """A Mesh of triangles given as three (x, y, z) or (x, y, z, w) corners each; without
    ``colors`` the fixed-function colour is the current colour."""
    positions = np.array([(*c, 1.0)[:4] for tri in corners for c in tri], dtype=np.float64)
    return sp.Mesh(positions, np.arange(len(positions)).reshape(-1, 3), colors=colors)


WHOLE = ((-1, -1, 0), (3, -1, 0), (-1, 3, 0))          # covers the whole viewport


def test_the_triangle_index_survives_clipping_at_the_near_plane():
    # triangle 2 crosses z = -w; the two before it lie outside the view
    outside = ((2, 2, 0), (3, 2, 0), (2, 3, 0))
    crossing = ((-1, -1, -3, 1), (3, -1, 0.5, 1), (-1, 3, 0.5, 1))
    colors = np.array([[1, 1, 1, 1]] * 6 + [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1]], float)
    mesh = triangles(outside, outside, crossing, colors=colors)
    clipped = clip_triangles(np.hstack([mesh.positions, colors]), mesh.triangles, 1.0)
    assert set(clipped[2].tolist()) == {2} and len(clipped[2]) == 2     # fanned into two
    ctx = flat_context()
    inside = [(12, 8), (6, 13), (15, 3)]          # x + y > 2/7 in NDC: the clipped quad
    ctx.trace_pixels([*inside, (3, 3)])
    ctx.draw(mesh)
    assert len(ctx.pixel_history(3, 3)) == 0      # cut away with the corner behind the eye
    for pixel in inside:
        (event,) = ctx.pixel_history(*pixel)
        assert event.triangle == 2
        # the corners' colours are the unit vectors: the colour is the barycentrics
        assert np.allclose(event.program_color[:3], event.barycentrics, atol=1e-9)
        assert abs(sum(event.barycentrics) - 1.0) < 1e-12


def test_barycentrics_reproduce_window_depth_under_perspective():
    ctx = sp.Context(32, 32)
    ctx.enable(sp.DEPTH_TEST)
    ctx.matrix_mode(sp.PROJECTION)
    ctx.perspective(60.0, 1.0, 0.5, 10.0)
    corners = ((-2, -1.5, -2), (1, -1, -6), (-0.5, 2, -3))
    ctx.trace_pixels([(8, 10), (14, 16)])
    ctx.draw(triangles(corners))
    clip = (ctx.get_matrix(sp.PROJECTION) @ np.c_[np.array(corners), np.ones(3)].T).T
    window_z = (clip[:, 2] / clip[:, 3] + 1.0) / 2.0
    for pixel in [(8, 10), (14, 16)]:
        (event,) = ctx.pixel_history(*pixel)
        b = np.array(event.barycentrics)
        screen = b * clip[:, 3] / (b @ clip[:, 3])          # perspective -> screen weights
        assert abs(screen @ window_z - event.depth) < 1e-6


def test_culled_triangles_do_not_appear():
    front = WHOLE
    back = ((-1, -1, 0.5), (-1, 3, 0.5), (3, -1, 0.5))   # clockwise
    ctx = flat_context()
    ctx.enable(sp.CULL_FACE)
    ctx.trace_pixels([(5, 5)])
    ctx.draw(triangles(back, front, back))
    fragments = [e for e in ctx.pixel_history(5, 5) if isinstance(e, FragmentEvent)]
    assert [e.triangle for e in fragments] == [1]


def test_a_depth_failure_is_recorded_and_changes_nothing():
    ctx = flat_context()
    ctx.trace_pixels([(4, 9)])
    ctx.color(0.2, 0.4, 0.6)
    ctx.draw(triangles(((-1, -1, -0.5), (3, -1, -0.5), (-1, 3, -0.5))), label="near")
    ctx.color(1.0, 0.0, 0.0)
    ctx.draw(triangles(WHOLE), label="far")
    near, far = ctx.pixel_history(4, 9)
    assert (near.call.name, far.call.name) == ("draw near", "draw far")
    assert near.depth_passed is True and near.depth_before == 1.0
    assert near.depth_after == pytest.approx(0.25)
    assert far.depth_passed is False and far.depth == pytest.approx(0.5)
    assert far.depth_before == far.depth_after == near.depth_after
    assert far.color_after == near.color_after == (51, 102, 153, 255)
    assert far.program_color == (1.0, 0.0, 0.0, 1.0)      # shaded for the history only
    assert far.stencil_passed is None and far.stencil_before is None


def test_blending_result_and_colour_mask_are_recorded():
    ctx = flat_context()
    ctx.clear_color(0.0, 0.0, 1.0, 1.0)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    ctx.trace_pixels([(0, 0), (15, 15)])
    ctx.enable(sp.BLEND)
    ctx.blend_func(sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA)
    ctx.color_mask(True, True, True, False)
    ctx.color(1.0, 0.5, 0.0, 0.25)
    ctx.draw(triangles(WHOLE))
    for pixel in [(0, 0), (15, 15)]:
        (event,) = ctx.pixel_history(*pixel)
        assert event.color_before == (0, 0, 255, 255)
        # alpha is masked: the blend's alpha (0.25^2 + 0.75) is not written
        assert event.color_after == (64, 32, 191, 255)
        assert event.program_color == (1.0, 0.5, 0.0, 0.25)


def test_clears_are_events_and_respect_the_scissor_box():
    ctx = sp.Context(8, 8)
    ctx.trace_pixels([(1, 1), (6, 6)])
    ctx.clear_color(1.0, 0.0, 0.0, 1.0)
    ctx.enable(sp.SCISSOR_TEST)
    ctx.scissor(0, 0, 4, 4)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.STENCIL_BUFFER_BIT)
    (event,) = ctx.pixel_history(1, 1)
    assert event.color_after == (255, 0, 0, 255) and event.stencil_after == 0
    assert event.depth_after is None and event.call.state["mask"] == [
        "COLOR_BUFFER_BIT", "STENCIL_BUFFER_BIT"]
    assert len(ctx.pixel_history(6, 6)) == 0 and ctx.pixel_history(6, 6).final_color is None


def test_end_trace_stops_recording_and_a_new_trace_starts_empty():
    ctx = flat_context()
    ctx.trace_pixels([(2, 2)])
    ctx.draw(triangles(WHOLE))
    ctx.end_trace()
    ctx.draw(triangles(WHOLE))
    assert len(ctx.pixel_history(2, 2)) == 1
    ctx.trace_pixels([(3, 3)])
    assert len(ctx.pixel_history(3, 3)) == 0
    with pytest.raises(ValueError, match="x, y"):
        ctx.pixel_history(2, 2)


def test_hdr_colours_are_floats():
    ctx = sp.Context(4, 4, hdr=True)
    ctx.trace_pixels([(1, 2)])
    ctx.color(2.0, 0.5, -1.0, 1.0)
    ctx.draw(triangles(WHOLE))
    (event,) = ctx.pixel_history(1, 2)
    assert event.color_after == (2.0, 0.5, -1.0, 1.0) == event.program_color


@pytest.mark.parametrize("pixels, error, match", [
    ([(16, 0)], ValueError, r"pixels\[0\]: \(16, 0\) lies outside the 16x16"),
    ([(0, 0), (0, -1)], ValueError, r"pixels\[1\]"),
    ([(1.5, 2)], TypeError, r"pixels\[0\] x"),
    ([(1, 2, 3)], TypeError, r"pixels\[0\]: expected an \(x, y\) pair"),
    (5, TypeError, "pixels"),
    ("ab", TypeError, "pixels"),
])
def test_bad_traced_pixels_are_rejected(pixels, error, match):
    ctx = sp.Context(16, 16)
    with pytest.raises(error, match=match):
        ctx.trace_pixels(pixels)


def test_bad_history_queries_and_labels_are_rejected():
    ctx = sp.Context(16, 16)
    with pytest.raises(ValueError, match="x, y: no pixel is traced"):
        ctx.pixel_history(0, 0)
    ctx.trace_pixels([(0, 0)])
    with pytest.raises(ValueError, match=r"x, y: pixel \(99, 0\) is not traced"):
        ctx.pixel_history(99, 0)
    with pytest.raises(TypeError, match="y"):
        ctx.pixel_history(0, 0.0)
    with pytest.raises(TypeError, match="label"):
        ctx.draw(triangles(WHOLE), label=3)


def test_the_gl_twin_refuses_to_trace(gl_twin):
    """Tracing is a device capability: the GL device has none, says so at trace_pixels
    and draws on untraced."""
    twin = gl_twin(4, 4)
    assert sp.Context(4, 4).device.can_trace and not twin.device.can_trace
    with pytest.raises(NotImplementedError, match=r"trace_pixels: the GLDevice .*can_trace"):
        twin.trace_pixels([(0, 0)])
    twin.draw(triangles(WHOLE))
    assert twin.read_pixels()[0, 0, 3] == 255
