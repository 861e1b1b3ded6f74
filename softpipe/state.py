"""The GL state that the stages read, as plain data (the Context's setters fill it).

Kept apart from the stages, as Mesa's softpipe keeps ``sp_state_*.c`` apart from
``sp_setup.c``: a stage receives a snapshot and never calls back into the Context.
Defaults are GL's (OpenGL 2.1 spec, tables 6.9-6.20).
"""

from __future__ import annotations

from copy import copy
from dataclasses import dataclass, field
from typing import TypedDict

import numpy as np

from . import constants as gl


def _rgba(*values: float) -> np.ndarray:
    return np.array(values, dtype=np.float64)


@dataclass
class Light:
    """One of LIGHT0..7. ``position`` and ``spot_direction`` are in eye coordinates:
    glLightfv transforms them by the modelview matrix current at the call."""

    enabled: bool = False
    ambient: np.ndarray = field(default_factory=lambda: _rgba(0, 0, 0, 1))
    diffuse: np.ndarray = field(default_factory=lambda: _rgba(0, 0, 0, 1))
    specular: np.ndarray = field(default_factory=lambda: _rgba(0, 0, 0, 1))
    position: np.ndarray = field(default_factory=lambda: _rgba(0, 0, 1, 0))
    spot_direction: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -1.0]))
    spot_exponent: float = 0.0
    spot_cutoff: float = 180.0
    constant_attenuation: float = 1.0
    linear_attenuation: float = 0.0
    quadratic_attenuation: float = 0.0


def default_lights() -> list[Light]:
    """GL defaults: LIGHT0 has white diffuse and specular, the others are black."""
    lights = [Light() for _ in range(gl.MAX_LIGHTS)]
    lights[0].diffuse = _rgba(1, 1, 1, 1)
    lights[0].specular = _rgba(1, 1, 1, 1)
    return lights


@dataclass
class Material:
    """glMaterialfv state (front and back share it: softpipe has no two-sided lighting)."""

    ambient: np.ndarray = field(default_factory=lambda: _rgba(0.2, 0.2, 0.2, 1))
    diffuse: np.ndarray = field(default_factory=lambda: _rgba(0.8, 0.8, 0.8, 1))
    specular: np.ndarray = field(default_factory=lambda: _rgba(0, 0, 0, 1))
    emission: np.ndarray = field(default_factory=lambda: _rgba(0, 0, 0, 1))
    shininess: float = 0.0


@dataclass
class Lighting:
    """Everything GL 1.x per-vertex lighting reads."""

    enabled: bool = False
    color_material: bool = False
    normalize: bool = False
    model_ambient: np.ndarray = field(default_factory=lambda: _rgba(0.2, 0.2, 0.2, 1))
    lights: list[Light] = field(default_factory=default_lights)
    material: Material = field(default_factory=Material)

    def snapshot(self) -> Lighting:
        """A copy that later glLight/glMaterial calls do not change (shallow: those calls
        put new arrays in, they never write into the ones held)."""
        snapshot = copy(self)
        snapshot.lights = [copy(light) for light in self.lights]
        snapshot.material = copy(self.material)
        return snapshot


@dataclass
class FragmentOps:
    """Per-fragment operation state: scissor, stencil, depth, blend, write masks."""

    scissor_test: bool = False
    scissor: tuple[int, int, int, int] = (0, 0, 0, 0)
    stencil_test: bool = False
    stencil_func: int = gl.ALWAYS
    stencil_ref: int = 0
    stencil_value_mask: int = 0xFF
    stencil_fail: int = gl.KEEP
    stencil_depth_fail: int = gl.KEEP
    stencil_depth_pass: int = gl.KEEP
    stencil_write_mask: int = 0xFF
    depth_test: bool = False
    depth_func: int = gl.LESS
    depth_mask: bool = True
    blend: bool = False
    blend_src_rgb: int = gl.ONE
    blend_dst_rgb: int = gl.ZERO
    blend_src_alpha: int = gl.ONE
    blend_dst_alpha: int = gl.ZERO
    blend_color: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    color_mask: tuple[bool, ...] = (True, True, True, True)


@dataclass
class Rasterization:
    """Culling, polygon offset, viewport, depth range and GL_MULTISAMPLE (on by default,
    as in GL; it only matters on a multisample framebuffer)."""

    cull_face_enabled: bool = False
    cull_face: int = gl.BACK
    front_face: int = gl.CCW
    polygon_offset_fill: bool = False
    polygon_offset_factor: float = 0.0
    polygon_offset_units: float = 0.0
    viewport: tuple[int, int, int, int] = (0, 0, 0, 0)
    depth_range: tuple[float, float] = (0.0, 1.0)
    multisample: bool = True


class ClearValues(TypedDict):
    """What glClearColor, glClearDepth and glClearStencil set: (r, g, b, a), depth, stencil."""

    color: tuple[float, ...]
    depth: float
    stencil: int


CLEAR_VALUES: ClearValues = {"color": (0.0, 0.0, 0.0, 0.0), "depth": 1.0, "stencil": 0}
"""GL's initial glClearColor, glClearDepth and glClearStencil (what a new framebuffer is
cleared to); copy it before changing it."""
