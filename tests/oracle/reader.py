"""An independent reader of the oracle's bundles: it draws a scene from its folder alone
(scene.json, the .npz files), with nothing of softpipe.oracle, as a variant in another
API would: the calls in order on a Context, enumerants by their GL names, meshes and
textures from their arrays, programs from their recipes (docs/oracle.md, "The bundle").
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import softpipe as sp
from softpipe import programs


def enumerant(text: str) -> int:
    """``"NAME"`` or ``"NAME|NAME"`` -> the OR of softpipe's constants of those names."""
    value = 0
    for name in text.split("|"):
        value |= getattr(sp, name)
    return value


def arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as archive:
        return dict(archive)


def texture(folder: Path, entry: dict):
    level0 = arrays(folder / entry["file"])["level0"]
    filters = {"min_filter": getattr(sp, entry["min_filter"]),
               "mag_filter": getattr(sp, entry["mag_filter"]), "lod_bias": entry["lod_bias"]}
    if entry["kind"] == "cube":
        return sp.textures.CubeMap(level0, seamless=entry["seamless"], **filters)
    return sp.textures.Texture2D(level0, wrap_s=getattr(sp, entry["wrap_s"]),
                                 wrap_t=getattr(sp, entry["wrap_t"]), **filters)


def program(entry: dict):
    made = getattr(programs, entry["factory"])
    return made if entry["factory"] == "DECAL" else made(**entry["kwargs"])


def draw_bundle(folder: Path) -> np.ndarray:
    """The scene of the bundle in ``folder`` drawn by softpipe: (H, W, 4) float32, top row
    first."""
    scene = json.loads((folder / "scene.json").read_text())
    meshes = {name: sp.Mesh(**arrays(folder / path)) for name, path in scene["meshes"].items()}
    textures = {name: texture(folder, entry) for name, entry in scene["textures"].items()}
    made = {name: program(entry) for name, entry in scene["programs"].items()}
    ctx = sp.Context(scene["width"], scene["height"], samples=scene["samples"])
    for name, *arguments in scene["calls"]:
        if name == "draw":
            draw = arguments[0]
            ctx.draw(meshes[draw["mesh"]],
                     None if draw.get("program") is None else made[draw["program"]],
                     uniforms=draw.get("uniforms") or None,
                     textures={key: textures[value]
                               for key, value in draw.get("textures", {}).items()},
                     label=draw.get("label"))
        else:
            getattr(ctx, name)(*(enumerant(a) if isinstance(a, str) else a
                                 for a in arguments))
    return ctx.read_pixels_float()
