"""The part every vertex program of chapter 7 shares (C7E1v_reflection, C7E3v_refraction,
C7E5v_dispersion): the vertex and its normal in world space and the view vector.

Cg::

    oPosition = mul(modelViewProj, position);
    float3 positionW = mul(modelToWorld, position).xyz;
    float3 N = mul((float3x3)modelToWorld, normal);  N = normalize(N);
    float3 I = positionW - eyePositionW;

As in Cg, the normal goes through modelToWorld's upper 3x3 (not its inverse transpose):
right for rotations, translations and uniform scales, which is what the lecture's
examples use. A mesh without normals or texture coordinates gets GL's current values,
(0, 0, 1) and (0, 0).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..cg import normalize, per_vertex
from . import uniforms as read


@dataclass(frozen=True)
class WorldVertices:
    """Per-vertex values of the chapter 7 vertex programs, all (N, k) float64."""

    clip: np.ndarray          # oPosition (N, 4)
    texcoord: np.ndarray      # oTexCoord (N, 2)
    position: np.ndarray      # positionW (N, 3)
    normal: np.ndarray        # N, unit length (zero where the normal is zero)
    incident: np.ndarray      # I = positionW - eyePositionW, not normalized


def world_vertices(attributes: Mapping[str, np.ndarray],
                   uniforms: Mapping[str, Any]) -> WorldVertices:
    """The shared lines of C7E1v/C7E3v/C7E5v, after checking ``modelToWorld`` (4, 4) and
    ``eyePositionW`` (3,)."""
    model_to_world = read.array(uniforms, "modelToWorld", (4, 4))
    eye = read.array(uniforms, "eyePositionW", (3,))
    position = attributes["position"]
    n = len(position)
    normal = attributes.get("normal")
    if normal is None:
        normal = np.broadcast_to([0.0, 0.0, 1.0], (n, 3))
    texcoord = attributes.get("texcoord")
    if texcoord is None:
        texcoord = np.zeros((n, 2))
    position_w = (position @ model_to_world.T)[:, :3]
    normal_w = per_vertex(normalize, normal @ model_to_world[:3, :3].T)
    return WorldVertices(clip=position @ uniforms["modelViewProj"].T,
                         texcoord=np.ascontiguousarray(texcoord, dtype=np.float64),
                         position=position_w, normal=normal_w, incident=position_w - eye)
