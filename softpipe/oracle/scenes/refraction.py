"""Refraction, the Fresnel factor and dispersion (the lecture's sections 3b-3c, C7E3v-C7E6f)
at their hard cases: total internal reflection, grazing incidence, normal incidence at
a sphere's centre against grazing at its rim, and the order of the colour fringes."""

from __future__ import annotations

import numpy as np

from softpipe.shapes import wall
from softpipe.textures import checker_decal

from ..scene import ProgramSpec, Scene
from . import common, golden
from .environment_maps import FRONT_EYE, face_cube

BUBBLE = 1.3
"""etaRatio of water into air: total internal reflection where sin(i) > 1 / 1.3."""
GLASS = 1.0 / 1.5
TRANSMITTANCE = 0.85
DISPERSION = (0.72, 0.66, 0.60)
"""etaRatio per channel, red's largest (blue bends most: normal dispersion), spread wide
so the fringes are pixels wide."""
FRESNEL = {"fresnelBias": 0.05, "fresnelScale": 1.4, "fresnelPower": 2.0}
"""The factor is 0.05 at normal incidence and 1.45 at grazing: the empirical factor
extrapolates past 1 at the rim, the clamped one stops at 1."""
GRAZING_EYE = (0.25, 2.6, 0.55)
"""Above the wall z = 0 and nearly in its plane: incidence from about 65 degrees at the
bottom of the picture to nearly 90 at the top."""


def _scene(name: str, description: str, probes: tuple[str, ...], program: ProgramSpec,
           uniforms: dict, textures: dict, on_wall: bool) -> Scene:
    eye = GRAZING_EYE if on_wall else FRONT_EYE
    uniforms = {"modelToWorld": np.eye(4).tolist(), "eyePositionW": list(eye), **uniforms}
    camera = (common.camera(eye, fovy=50.0, center=(0.0, -0.4, 0.0)) if on_wall
              else common.camera(eye))
    mesh = "wall" if on_wall else "sphere"
    calls = [*common.clear(0.05, 0.05, 0.05), *camera, ("enable", "DEPTH_TEST"),
             ("enable", "CULL_FACE"),
             ("draw", {"mesh": mesh, "program": "program", "uniforms": uniforms,
                       "textures": {key: key.removesuffix("Map") for key in textures},
                       "label": f"draw{mesh.title()}"})]
    meshes = {"wall": wall(2.0, cells=8)} if on_wall else {"sphere": common.icosphere()}
    return Scene(name, description, probes, common.SIZE, common.SIZE, tuple(calls), meshes=meshes,
                 textures={key.removesuffix("Map"): value for key, value in textures.items()},
                 programs={"program": program})


def _refraction(name: str, description: str, probes: tuple[str, ...], formula: str,
                on_wall: bool, eta: float = GLASS) -> Scene:
    uniforms: dict = {"transmittance": TRANSMITTANCE}
    uniforms.update({"smallAngleC": 1.0} if formula == "small_angle" else {"etaRatio": eta})
    return _scene(name, description, ("refraction", *probes),
                  ProgramSpec("refraction_program", {"formula": formula}), uniforms,
                  {"environmentMap": common.environment() if on_wall else face_cube("LINEAR"),
                   "decalMap": checker_decal(64, 8)}, on_wall)


@golden
def refraction_tir_cg() -> Scene:
    return _refraction(
        "refraction-tir-cg",
        "A sphere refracting with etaRatio 1.3 (Cg's refract): the outer ring, where "
        "sin(i) > 1/1.3, is total internal reflection (T = 0, whose cube lookup GL leaves "
        "undefined; softpipe reads the +Z face's centre), the disc inside refracts.",
        ("tir", "cube-face"), "cg", False, BUBBLE)


@golden
def refraction_tir_slide() -> Scene:
    return _refraction(
        "refraction-tir-slide",
        "The TIR sphere with the slide's formula (no sqrt of a negative radicand): the "
        "same ring and disc as Cg's.", ("tir", "cube-face"), "slide", False, BUBBLE)


@golden
def refraction_grazing_cg() -> Scene:
    return _refraction(
        "refraction-grazing-cg",
        "A wall seen nearly edge-on refracting into glass (Cg's refract, 1/1.5): "
        "incidence runs to 90 degrees towards the top, where T nears the critical "
        "direction.", ("grazing",), "cg", True)


@golden
def refraction_grazing_slide() -> Scene:
    return _refraction(
        "refraction-grazing-slide",
        "The grazing wall with the slide's formula: the same vector as Cg's by algebra.",
        ("grazing",), "slide", True)


@golden
def refraction_grazing_small_angle() -> Scene:
    return _refraction(
        "refraction-grazing-small-angle",
        "The grazing wall with the small-angle formula t = normalize(i - c n), c = 1: "
        "far from the exact T at grazing incidence (the whole wall).",
        ("grazing", "small-angle"), "small_angle", True)


def _dispersion(name: str, description: str, probes: tuple[str, ...], fresnel: str,
                per_fragment: bool = False) -> Scene:
    return _scene(name, description, ("dispersion", "fresnel", *probes),
                  ProgramSpec("dispersion_program",
                              {"fresnel": fresnel, "per_fragment": per_fragment}),
                  {"etaRatio": list(DISPERSION), **FRESNEL},
                  {"environmentMap": face_cube("LINEAR", cells=8, grey=True)}, False)


@golden
def fresnel_empirical() -> Scene:
    return _dispersion(
        "fresnel-empirical",
        "A dispersing sphere with Cg's empirical Fresnel factor per vertex: refraction "
        "at the centre (normal incidence, factor 0.05), reflection at the rim (grazing, "
        "1.45: lerp extrapolates), colour fringes at the checker edges.",
        ("fresnel-0", "fresnel-90"), "empirical")


@golden
def fresnel_clamped() -> Scene:
    return _dispersion(
        "fresnel-clamped",
        "The dispersing sphere with the slide's clamped factor: the rim stops at pure "
        "reflection.", ("fresnel-0", "fresnel-90", "clamp"), "clamped")


@golden
def fresnel_exact() -> Scene:
    return _dispersion(
        "fresnel-exact",
        "The dispersing sphere with the exact Fresnel equations (etaRatio.y): 4% "
        "reflection at the centre rising to total at the rim.",
        ("fresnel-0", "fresnel-90", "fresnel-exact"), "exact")


@golden
def dispersion_per_fragment() -> Scene:
    return _dispersion(
        "dispersion-per-fragment",
        "The dispersing sphere computed per fragment (empirical factor): red, green and "
        "blue refract by their own etaRatio, so each checker edge splits into fringes, "
        "blue's displaced furthest.", ("dispersion-order",), "empirical", True)
