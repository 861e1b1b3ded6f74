"""Refraction, Fresnel and chromatic dispersion (lecture sections 3b and 3c): the glass
sphere's first interface in the analytic environment, scored against a ray-traced sphere
with Snell refraction, exact Fresnel reflectance and one ray per channel; measured are
Cg's refract against the slide's formula and the small-angle one, the empirical Fresnel
approximation against the exact one, and three etas against one."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from softpipe.programs.dispersion import dispersion_program
from softpipe.programs.refraction import refraction_program

from .. import references as ref
from .common import (
    Image,
    Setup,
    Variant,
    cube_map,
    sphere_camera,
    sphere_run,
    sphere_setup,
    white_texture,
)

GLASS_ETA = 1.0 / 1.5
DISPERSION_ETAS = (1.0 / 1.47, 1.0 / 1.52, 1.0 / 1.57)
SCHLICK = {"fresnelBias": 0.04, "fresnelScale": 0.96, "fresnelPower": 5.0}
"""Schlick's fit of glass's Fresnel reflectance (R0 = ((1 - 1.5) / (1 + 1.5))^2 = 0.04,
power 5) as the empirical formula's bias, scale and power."""


@lru_cache(maxsize=8)
def _glass_reference(size: tuple[int, int], shade_name: str, samples: int) -> Image:
    shade = {"glass": ref.glass_shade(GLASS_ETA), "fresnel": ref.fresnel_shade(GLASS_ETA),
             "dispersion": ref.dispersion_shade(DISPERSION_ETAS, DISPERSION_ETAS[1])}
    return ref.sphere_image(sphere_camera(size), shade[shade_name], samples=samples)


def _glass_setup(size, shade_name, variants) -> Setup:
    return sphere_setup(_glass_reference(size, shade_name, ref.DEFAULT_SAMPLES), variants)


def make_refraction(size) -> Setup:
    textures = {"decalMap": white_texture(), "environmentMap": cube_map(512)}
    base = {"transmittance": 1.0, "etaRatio": GLASS_ETA}
    c_matched = 1.0 / GLASS_ETA - 1.0
    variants = [
        Variant("Cg refract", sphere_run(size, refraction_program("cg"), textures, base)),
        Variant("slide's t = r i + (w - k) n",
                sphere_run(size, refraction_program("slide"), textures, base)),
        Variant(f"small angle, c = {c_matched:.2f}",
                sphere_run(size, refraction_program("small_angle"), textures,
                           {**base, "smallAngleC": c_matched}),
                "c = 1/eta - 1 matches Snell near normal incidence"),
        Variant("small angle, c = 1 (the slide's)",
                sphere_run(size, refraction_program("small_angle"), textures,
                           {**base, "smallAngleC": 1.0})),
    ]
    return _glass_setup(size, "glass", variants)


def _dispersion_run(size, etas, fresnel="empirical", per_fragment=False, factors=SCHLICK):
    uniforms = {"etaRatio": np.array(etas), **factors}
    return sphere_run(size, dispersion_program(fresnel, per_fragment),
                      {"environmentMap": cube_map(512)}, uniforms)


def make_fresnel(size) -> Setup:
    etas = (GLASS_ETA,) * 3
    variants = [
        Variant("empirical (Schlick's 0.04, 0.96, 5), per vertex", _dispersion_run(size, etas)),
        Variant("empirical, clamped, per vertex", _dispersion_run(size, etas, "clamped")),
        Variant("empirical (0.1, 1, 2), per vertex",
                _dispersion_run(size, etas, factors={"fresnelBias": 0.1, "fresnelScale": 1.0,
                                                     "fresnelPower": 2.0}),
                "bias, scale, power picked by eye, not fitted"),
        Variant("exact Fresnel, per vertex", _dispersion_run(size, etas, "exact")),
        Variant("empirical (Schlick's), per fragment",
                _dispersion_run(size, etas, per_fragment=True)),
    ]
    return _glass_setup(size, "fresnel", variants)


def make_dispersion(size) -> Setup:
    variants = [
        Variant("one eta (no dispersion), exact Fresnel",
                _dispersion_run(size, (DISPERSION_ETAS[1],) * 3, "exact")),
        Variant("three etas, exact Fresnel, per vertex",
                _dispersion_run(size, DISPERSION_ETAS, "exact")),
        Variant("three etas, Schlick, per vertex", _dispersion_run(size, DISPERSION_ETAS)),
        Variant("three etas, Schlick, per fragment",
                _dispersion_run(size, DISPERSION_ETAS, per_fragment=True)),
    ]
    return _glass_setup(size, "dispersion", variants)
