"""The check: classify each pixel where a variant's image differs from softpipe's
reference by the GL precision rule that allows it, or as unexplained (docs/oracle.md,
"The check").

A pixel **differs** when a channel of the variant's RGB8 is more than :data:`TOLERANCE`
from the reference's. Each class has an **envelope**: per pixel and channel the
[min, max] over the reference and softpipe's renders of that class's perturbed copies of
the scene (:mod:`.perturb`), widened by the tolerance. A differing pixel takes the first
class, in :data:`CLASSES` order, whose envelope holds it:

1. ``coverage``: the shift envelope (the scene moved by (+-1/32, +-1/32) px: GL 4.6
   section 14.6.1, a vertex snaps to a grid of ``GL_SUBPIXEL_BITS`` >= 4 bits) where the
   pixel's coverage changes in some shifted render (within 1/32 px of an edge);
2. ``silhouette``: the same envelope, coverage unchanged (colour that changes fast
   across the pixel: grazing reflection, a NEAREST texel edge);
3. ``lookup-tie``: the eye and light position uniforms moved by +-1e-4 of their distance
   on each axis (texel-boundary and cube-face ties, the lat-long seam, the sphere-map rim);
4. ``tir``: ``etaRatio`` scaled by 1 +- 1e-5 (the TIR boundary);
5. ``mip-level``: every mipmapped texture's LOD bias at +-0.06 (GL 4.6 section 8.14.1;
   llvmpipe's log2 is up to 0.044 off);
6. ``undefined``: where a refracting program looks up its cube map with T = 0 (total
   internal reflection: Cg's ``refract`` returns the zero vector, whose cube face GL
   leaves undefined): the pixels that change when the texels softpipe reads for the zero
   vector are set to 0 and to 1; any value is allowed there;
7. ``unexplained``: the rest.

A scene **passes** when its unexplained pixels are at most :func:`budget`:
``max(0, floor(5e-4 W H))``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import perturb
from .perturb import POSITION_UNIFORMS, SCALED_UNIFORMS, shifted, uses_uniform
from .replay import Rendering, render
from .scene import Scene

TOLERANCE = 2
"""A channel differs when it is more than 2/255 (2 steps of 8 bits) from the reference."""

SHIFT_PX = 1 / 32
"""The coverage class's vertex shift, in pixels (a 4-bit subpixel grid's half step)."""

POSITION_RELATIVE = 1e-4
ETA_RELATIVE = 1e-5
LOD_BIAS = 0.06

UNEXPLAINED_FRACTION = 5e-4
"""A scene fails when more than this share of its pixels is unexplained."""

CLASSES = ("coverage", "silhouette", "lookup-tie", "tir", "mip-level", "undefined",
           "unexplained")
"""The pixel classes in the order they are tried; a class map holds ``1 + index`` (0 is a
pixel that does not differ)."""


def budget(width: int, height: int) -> int:
    """The unexplained pixels a ``width`` x ``height`` scene may have and pass."""
    return max(0, math.floor(UNEXPLAINED_FRACTION * width * height))


@dataclass(frozen=True)
class Envelopes:
    """The perturbed references of one scene, rendered once by :func:`envelopes` and used
    for any number of variants.

    ``bounds[cls] = (low, high)``: (H, W, 3) int16, the per-channel min and max over that
    class's renders (the shift class under ``"coverage"``; the silhouette shares it);
    a class whose perturbation does not apply to the scene has no entry.
    ``coverage_changed``: (H, W) bool, where some shifted render's coverage differs from
    the reference's. ``renders``: how many perturbed renders were made.
    """

    scene: str
    width: int
    height: int
    bounds: dict[str, tuple[np.ndarray, np.ndarray]]
    coverage_changed: np.ndarray
    renders: int


def perturbations(scene: Scene) -> dict[str, list[Scene]]:
    """The perturbed copies of ``scene``, by class (those that apply to it)."""
    classes = {"coverage": [shifted(scene, sx * SHIFT_PX, sy * SHIFT_PX)
                            for sx in (-1, 1) for sy in (-1, 1)]}
    if uses_uniform(scene, POSITION_UNIFORMS):
        classes["lookup-tie"] = [perturb.with_uniform_offsets(scene, axis, sign, POSITION_RELATIVE)
                                 for axis in range(3) for sign in (-1.0, 1.0)]
    if uses_uniform(scene, SCALED_UNIFORMS):
        classes["tir"] = [perturb.with_scaled_uniforms(scene, 1.0 + sign * ETA_RELATIVE)
                          for sign in (-1.0, 1.0)]
    if perturb.mipmapped_textures(scene):
        classes["mip-level"] = [perturb.with_lod_bias(scene, sign * LOD_BIAS)
                                for sign in (-1.0, 1.0)]
    if perturb.refracted_cube_maps(scene):
        classes["undefined"] = [perturb.with_marked_zero_lookup(scene, value)
                                for value in (0.0, 1.0)]
    return classes


def envelopes(scene: Scene, draw: Callable[[Scene], Rendering] = render) -> Envelopes:
    """Render ``scene`` and its perturbed copies on softpipe (``draw``) into the class
    envelopes (class docstring)."""
    reference = draw(scene)
    assert reference.coverage is not None
    bounds: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    changed = np.zeros(reference.coverage.shape, dtype=bool)
    renders = 0
    for name, scenes in perturbations(scene).items():
        low = high = reference.rgb8.astype(np.int16)
        for perturbed in scenes:
            rendering = draw(perturbed)
            renders += 1
            low, high = np.minimum(low, rendering.rgb8), np.maximum(high, rendering.rgb8)
            if name == "coverage":
                assert rendering.coverage is not None
                changed |= rendering.coverage != reference.coverage
        if name == "undefined":                   # any value where the lookup changed
            marked = (low != reference.rgb8) | (high != reference.rgb8)
            low = np.where(marked, np.int16(-255), reference.rgb8)
            high = np.where(marked, np.int16(2 * 255), reference.rgb8)
        bounds[name] = (low, high)
    return Envelopes(scene.name, scene.width, scene.height, bounds, changed, renders)


@dataclass(frozen=True)
class Verdict:
    """The check of one scene: ``counts`` of differing pixels per class (every class of
    :data:`CLASSES`), ``class_map`` (H, W) int8 (0: same, else ``1 +`` the class's index),
    ``max_diff`` the largest channel difference in 8-bit steps, ``budget`` the unexplained
    pixels allowed. A scene with no variant image has ``missing`` (why) and no map."""

    scene: str
    width: int
    height: int
    counts: dict[str, int] = field(default_factory=dict)
    class_map: np.ndarray | None = None
    max_diff: int = 0
    budget: int = 0
    missing: str | None = None

    @property
    def differing(self) -> int:
        return sum(self.counts.values())

    @property
    def unexplained(self) -> int:
        return self.counts.get("unexplained", 0)

    @property
    def passed(self) -> bool:
        return self.missing is None and self.unexplained <= self.budget

    def as_dict(self) -> dict:
        """The verdict as JSON data (no class map)."""
        return {"scene": self.scene, "width": self.width, "height": self.height,
                "passed": self.passed, "missing": self.missing,
                "differing": self.differing, "counts": dict(self.counts),
                "unexplained": self.unexplained, "budget": self.budget,
                "max_diff": self.max_diff}


def missing(scene: Scene, why: str) -> Verdict:
    """The verdict of a scene the variant gave no image of: failed, ``why`` said."""
    return Verdict(scene.name, scene.width, scene.height,
                   budget=budget(scene.width, scene.height), missing=why)


def classify(reference_rgb8: np.ndarray, variant_rgb8: np.ndarray,
             envelopes: Envelopes) -> Verdict:
    """Classify each pixel where ``variant_rgb8`` differs from ``reference_rgb8`` (both
    (H, W, 3) uint8, top row first) by ``envelopes`` (module docstring)."""
    shape = (envelopes.height, envelopes.width, 3)
    for name, image in (("reference_rgb8", reference_rgb8), ("variant_rgb8", variant_rgb8)):
        if not isinstance(image, np.ndarray) or image.dtype != np.uint8:
            raise TypeError(f"{name}: expected a uint8 array, got "
                            f"{getattr(image, 'dtype', type(image).__name__)}")
        if image.shape != shape:
            raise ValueError(f"{name}: expected shape {shape} ({envelopes.scene}), got "
                             f"{image.shape}")
    reference = reference_rgb8.astype(np.int16)
    variant = variant_rgb8.astype(np.int16)
    difference = np.abs(variant - reference).max(axis=2)
    left = difference > TOLERANCE
    class_map = np.zeros(shape[:2], dtype=np.int8)
    for index, name in enumerate(CLASSES):
        if name == "unexplained":
            chosen = left
        else:
            key = "coverage" if name == "silhouette" else name
            if key not in envelopes.bounds:
                continue
            low, high = envelopes.bounds[key]
            inside = ((variant >= np.minimum(low, reference) - TOLERANCE)
                      & (variant <= np.maximum(high, reference) + TOLERANCE)).all(axis=2)
            chosen = left & inside
            if name == "coverage":
                chosen &= envelopes.coverage_changed
        class_map[chosen] = index + 1
        left = left & ~chosen
    counts = {name: int((class_map == index + 1).sum()) for index, name in enumerate(CLASSES)}
    return Verdict(envelopes.scene, envelopes.width, envelopes.height, counts, class_map,
                   int(difference.max(initial=0)), budget(envelopes.width, envelopes.height))
