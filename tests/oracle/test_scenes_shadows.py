"""The projected shadows on a general plane (softpipe/oracle/scenes/shadows.py): a point
light and a directional one (w = 0). The shadow's colour is the blend formula's, it lies
on the receiver only, and it falls where the rays from the light through the ball meet
the plane: a ray-plane intersection in NumPy, projected with the scene's own camera
matrices taken from an export's resolved draws."""

from __future__ import annotations

import json

import numpy as np
import pytest

from softpipe.oracle.bundle import export_scene
from softpipe.oracle.replay import render
from softpipe.oracle.scenes import SCENES, shadows

RECEIVER = np.array([0.8, 0.78, 0.65])
SHADOWED = np.rint(255 * 0.4 * RECEIVER)         # black at alpha 0.6 over the receiver


def window(point: np.ndarray, mvp: np.ndarray, size: int) -> np.ndarray:
    """(column, row from the top) of a world point (the modelview is the view here)."""
    clip = mvp @ np.append(point, 1.0)
    ndc = clip[:3] / clip[3]
    return np.array([(ndc[0] + 1) / 2 * size, (1 - ndc[1]) / 2 * size])


def shadow_centre(light) -> np.ndarray:
    """Where the ray from the light through the ball's centre meets the plane."""
    centre = np.array(shadows.BALL[:3])
    light = np.asarray(light, float)
    direction = centre - light[:3] if light[3] else -light[:3]
    t = -(shadows.NORMAL @ (centre - shadows.POINT)) / (shadows.NORMAL @ direction)
    return centre + t * direction


@pytest.mark.parametrize("name, light", [("shadow-general-plane", shadows.LIGHT),
                                         ("shadow-directional-light", shadows.SUN)])
def test_the_shadow_falls_where_the_light_s_rays_meet_the_plane(name, light, tmp_path):
    scene = SCENES[name]()
    image = render(scene).rgb8.astype(int)
    shadowed = (np.abs(image - SHADOWED) <= 1).all(axis=2)
    assert shadowed.sum() > 300
    export_scene(scene, tmp_path / name)
    draws = json.loads((tmp_path / name / "scene.json").read_text())["draws"]
    mvp = np.array(draws[0]["uniforms"]["modelViewProj"])        # the receiver's: the view
    expected = window(shadow_centre(light), mvp, scene.width)
    rows, columns = np.nonzero(shadowed)
    # the visible part's centroid: the ball hides some of the shadow, so within 4 px
    assert np.hypot(columns.mean() + 0.5 - expected[0], rows.mean() + 0.5 - expected[1]) < 4
    background = (image == np.rint(255 * np.array([0.1, 0.1, 0.15]))).all(axis=2)
    assert not (shadowed & background).any()             # clipped to the receiver

