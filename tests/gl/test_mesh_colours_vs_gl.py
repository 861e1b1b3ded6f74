"""A face-coloured mesh (as_mesh splits its vertices per colour) drawn by softpipe and by
OpenGL: the colour is the vertex colour unlit, the material lit, and the vertex colour as
ambient and diffuse material under COLOR_MATERIAL."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import softpipe as sp
from tests.conftest import set_camera

from .twin_helpers import both

SIZE = 96


def draw_coloured_box(ctx: sp.Context, lighting: str) -> None:
    box = trimesh.creation.box()
    box.visual.face_colors = np.array([[230, 40, 20, 255], [20, 200, 90, 255],
                                       [40, 60, 240, 255]] * 4, np.uint8)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.enable(sp.DEPTH_TEST)
    set_camera(ctx, (2.0, 1.6, 2.6), 40.0, near=1.0, far=10.0)
    if lighting != "off":
        ctx.enable(sp.LIGHTING)
        ctx.enable(sp.LIGHT0)
        ctx.light(sp.LIGHT0, sp.POSITION, (0.3, 1.0, 0.6, 0.0))
        ctx.material(sp.FRONT_AND_BACK, sp.AMBIENT_AND_DIFFUSE, (0.9, 0.8, 0.1, 1.0))
    if lighting == "colour material":
        ctx.enable(sp.COLOR_MATERIAL)
    ctx.draw(sp.as_mesh(box, crease_angle=30.0))


@pytest.mark.parametrize("lighting", ["off", "material", "colour material"])
def test_face_coloured_box_matches_gl(lighting):
    ref, twin = both(SIZE, SIZE)
    for ctx in (ref, twin):
        draw_coloured_box(ctx, lighting)
    ours, theirs = ref.read_pixels().astype(int), twin.read_pixels().astype(int)
    close = (np.abs(ours - theirs).max(axis=2) <= 2).mean()
    print(f"{lighting}: {close:.4f} of pixels within 2/255")
    assert close >= 0.995
    drawn = {tuple(p) for p in theirs[..., :3].reshape(-1, 3) if any(p)}
    if lighting == "material":                   # one material: yellow faces, no face colour
        assert all(r >= g > b for r, g, b in drawn)
    else:                                        # the face colours show, lit or not
        assert len({int(np.argmax(p)) for p in drawn}) == 3
