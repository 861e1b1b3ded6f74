"""The report's techniques, one module per chapter of the lecture: for each technique a
fixed reference scene, its ground truth and the variants drawn by softpipe.
``TECHNIQUES`` names them in the lecture's order (what ``--list`` prints and a full
run measures).

A technique's ``make(size)`` builds everything that is not per frame (meshes, textures,
the reference images) and returns a :class:`~.common.Setup`; each
:class:`~.common.Variant`'s ``run()`` draws its frames and returns their images,
(H, W, 4) float, top row first. Scenes with an object on an empty background score the
pixels the reference covers; the rest say so.

- :mod:`.common`: Setup, Variant, the helpers and the sphere scene several chapters share;
- :mod:`.environment_maps`: section 1, the mirror sphere;
- :mod:`.texture_filtering`: the receding textured plane (docs/textures.md);
- :mod:`.refraction`: sections 3b, 3c, the glass sphere (refraction, Fresnel, dispersion);
- :mod:`.bump_mapping`: section 2, the bump-mapped wall;
- :mod:`.planar_reflection`: section 3a, the stencil mirror;
- :mod:`.shadows`: section 4, the projected shadow.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .bump_mapping import BUMP_REFERENCE_BOUND, bump_reference, make_baking, make_normalization
from .common import Image, Setup, Variant, reference_check
from .environment_maps import (
    MIRROR_REFERENCE_BOUND,
    make_environment_kinds,
    make_envmap_resolution,
    make_multisampling,
    make_reflection_vectors,
    make_supersampling,
    mirror_reference_check,
)
from .planar_reflection import make_planar_mirror
from .refraction import make_dispersion, make_fresnel, make_refraction
from .shadows import SHADOW_FRAMES, make_shadow
from .texture_filtering import PLANE_REFERENCE_BOUND, make_sampling, plane_reference

__all__ = [
    "BUMP_REFERENCE_BOUND", "MIRROR_REFERENCE_BOUND", "PLANE_REFERENCE_BOUND", "TECHNIQUES",
    "Image", "Setup", "Technique", "Variant", "bump_reference", "mirror_reference_check",
    "plane_reference", "reference_check",
]


@dataclass(frozen=True)
class Technique:
    """A table of the report: ``name`` on the command line, the lecture section it
    measures, the scene and its reference in words, and ``make(size) -> Setup``."""

    name: str
    title: str
    lecture: str
    scene: str
    reference: str
    make: Callable[[tuple[int, int]], Setup]
    frames: int = 1


TECHNIQUES: dict[str, Technique] = {t.name: t for t in (
    Technique("reflection-vectors", "Per-vertex vs per-fragment reflection vectors",
              "1b (C7E1v/C7E2f)",
              "a mirror sphere (reflectivity 1) in the analytic environment, cube map 512, "
              "UV spheres of three tessellations",
              "ray-traced sphere, exact reflection, environment evaluated in closed form, "
              "16 rays per pixel; scored on the pixels the sphere covers wholly",
              make_reflection_vectors),
    Technique("environment-maps", "Cube map vs lat-long vs sphere map", "1a, 1b, 1c",
              "the mirror sphere, R per fragment (or map coordinates per vertex), maps of "
              "similar texel counts made at texel centres from the analytic environment",
              "as reflection-vectors", make_environment_kinds),
    Technique("envmap-resolution", "Environment-map resolution", "1b",
              "the mirror sphere, R per fragment, cube maps 32 ... 1024 (LINEAR, seamless)",
              "as reflection-vectors", make_envmap_resolution),
    Technique("supersampling", "Supersampling and multisampling, 1x to 16x", "1b",
              "the mirror sphere, R per fragment, cube map 512, rendered at k times the "
              "size and box-filtered down (each frame includes the filter), or into a "
              "multisample framebuffer of 4, 8 or 16 samples (the read-back resolves)",
              "as reflection-vectors, but scored on every pixel the sphere touches",
              make_supersampling),
    Technique("multisampling", "Multisampling on the silhouette, 1x to 16x", "1b",
              "the mirror sphere of 20,000 triangles, R per fragment, cube map 512, into a "
              "multisample "
              "framebuffer of 1 to 16 samples (GL_MULTISAMPLE: coverage and depth per "
              "sample, the program once per pixel), and supersampled for comparison",
              "as reflection-vectors, scored on the silhouette: the pixels the sphere "
              "covers in part",
              make_multisampling),
    Technique("sampling", "Texture filtering: NEAREST / LINEAR / mipmapped", "textures.md",
              "a receding textured plane (40 x 39.5 units, texture repeating every 2), a "
              "128 x 128 texture of a band-limited signal (plane waves)",
              "the signal averaged exactly over each of 16 sub-pixel footprints per pixel "
              "(product of sincs of the perspective map's local linearization); pixels "
              "covered wholly",
              make_sampling),
    Technique("refraction", "Cg refract vs the slide's formula vs small angle",
              "3b (C7E3v/C7E4f)",
              "a glass sphere's first interface, eta = 1/1.5, cube map 512",
              "ray-traced sphere, Snell refraction at the first interface, 16 rays per pixel, "
              "pixels covered wholly",
              make_refraction),
    Technique("fresnel", "Empirical vs exact Fresnel", "3c (C7E5v/C7E6f)",
              "the glass sphere, reflection and refraction (one eta) mixed by the "
              "reflection factor",
              "ray-traced sphere, exact Fresnel reflectance, exact reflection and refraction",
              make_fresnel),
    Technique("dispersion", "Chromatic dispersion", "3c (C7E5v/C7E6f)",
              "the glass sphere, etaRatio = 1/(1.47, 1.52, 1.57) (blue bends most)",
              "ray-traced sphere, one Snell ray per channel, exact Fresnel (eta of green)",
              make_dispersion),
    Technique("normalization", "Normalization cube map vs exact normalize",
              "2 (C8E1v/C8E2f)",
              "a bump-mapped wall lit by a near point light; normal map 256 x 256 "
              "(trilinear) of h = 0.04 sin(4 pi x) sin(4 pi y)",
              "per ray: the exact normal of h and the exact light vector, clamp(n . L, 0, 1), "
              "16 rays per pixel; pixels covered wholly", make_normalization),
    Technique("baking", "Baked vs per-frame bump lighting", "2",
              "the bump-mapped wall; baked with bump_program('exact') into textures",
              "as normalization", make_baking),
    Technique("planar-mirror", "Planar mirror with the stencil buffer", "3a",
              "softpipe.lecture.mirror's listing, lighting off (so every colour is a vertex "
              "colour and the reference can be exact)",
              "ray casting: camera rays against the figure and the floor, reflected rays "
              "from the floor against the figure (Moller-Trumbore), 16 rays per pixel",
              make_planar_mirror),
    Technique("shadow", "Projected shadow: every frame vs cached in a texture", "4",
              f"softpipe.lecture.shadow's scene over an animation of {SHADOW_FRAMES} frames, the "
              "light moving 4 units along x per frame; the ground's and the sky's pixels "
              "are scored, not the jet's or the light's (nor their neighbours)",
              "per ground point the segment to the light cast against the jet "
              "(Moller-Trumbore): the exact footprint, shadow = half the ground colour; "
              "16 rays per pixel; IoU of the shadowed pixels (variant: darker than the "
              "unshadowed ground by > 0.1; reference: shadow coverage >= 1/2)",
              make_shadow, frames=SHADOW_FRAMES),
)}
