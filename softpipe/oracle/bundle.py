"""Scenes as portable bundles: one folder per scene with ``scene.json``, the meshes and
textures as ``.npz``, each program's GLSL, and softpipe's reference image as float32
(``reference.npy``) and as PNG; ``manifest.json`` lists them (docs/oracle.md, "The
bundle"). :func:`load_scene` reads a bundle back into a :class:`~softpipe.oracle.scene.Scene`."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np

import softpipe as sp
from softpipe._version import __version__
from softpipe.mesh import Mesh
from softpipe.textures import CubeMap, Texture2D
from softpipe.textures.preview import png_bytes
from softpipe.textures.sources import read_image

from .replay import Rendering, build_programs, render
from .scene import ProgramSpec, Scene, plain

SUITE_VERSION = "1"
"""The suite's version: changes whenever a scene, or how it is drawn, changes."""

MESH_ARRAYS = ("positions", "triangles", "normals", "texcoords", "colors")
ENUM_NAMES = {value: name for name, value in vars(sp.constants).items()
              if name.isupper() and isinstance(value, int)}


class BundleError(ValueError):
    """A bundle that cannot be read: a missing or malformed file, named."""


def enum_name(value: int) -> str:
    return ENUM_NAMES[value]


def export_scene(scene: Scene, folder: Path) -> dict[str, Any]:
    """Write ``scene``'s bundle into ``folder`` (made); return its manifest entry."""
    folder.mkdir(parents=True, exist_ok=True)
    for sub in ("meshes", "textures", "programs"):
        (folder / sub).mkdir(exist_ok=True)
    draws: list[dict[str, Any]] = []

    def resolved(ctx: sp.Context, draw) -> None:
        state = ctx.state_snapshot()
        builtins = ctx.builtin_uniforms()
        draws.append({"mesh": draw["mesh"], "program": draw.get("program"),
                      "label": draw.get("label"),
                      "uniforms": plain({**{k: v for k, v in builtins.items()
                                            if k != "lighting"},
                                         **(draw.get("uniforms") or {})}),
                      "textures": dict(draw.get("textures", {})),
                      "ops": plain(dataclasses.asdict(state.ops)),
                      "raster": plain(dataclasses.asdict(state.raster))})

    reference = render(scene, on_draw=resolved)
    description = {
        "suite_version": SUITE_VERSION, "softpipe_version": __version__,
        "name": scene.name, "description": scene.description, "probes": list(scene.probes),
        "width": scene.width, "height": scene.height, "samples": scene.samples,
        "calls": plain([list(call) for call in scene.calls]),
        "meshes": {name: _write_mesh(mesh, folder, name)
                   for name, mesh in scene.meshes.items()},
        "textures": {name: _write_texture(texture, folder, name)
                     for name, texture in scene.textures.items()},
        "programs": _write_programs(scene, folder),
        "draws": draws,
        "reference": {"rgb8": "reference.png", "rgba32f": "reference.npy"},
    }
    (folder / "reference.png").write_bytes(png_bytes(reference.rgb8))
    np.save(folder / "reference.npy", reference.rgba32f)
    text = json.dumps(description, indent=1)
    (folder / "scene.json").write_text(text)
    return {"name": scene.name, "folder": folder.name, "probes": list(scene.probes),
            "width": scene.width, "height": scene.height,
            "sha256": hashlib.sha256(text.encode()).hexdigest()}


def write_manifest(folder: Path, entries: list[dict[str, Any]]) -> None:
    manifest = {"suite": "softpipe.oracle", "suite_version": SUITE_VERSION,
                "softpipe_version": __version__, "scenes": entries}
    (folder / "manifest.json").write_text(json.dumps(manifest, indent=1))


def _write_mesh(mesh: Mesh, folder: Path, name: str) -> str:
    path = f"meshes/{name}.npz"
    arrays: dict[str, Any] = {key: getattr(mesh, key) for key in MESH_ARRAYS
                              if getattr(mesh, key) is not None}
    np.savez(folder / path, **arrays)
    return path


def _write_texture(texture: Texture2D | CubeMap, folder: Path, name: str) -> dict[str, Any]:
    """Level 0 as float32 RGBA (2D: (H, W, 4), row 0 is t = 0; cube: (6, N, N, 4), +X
    first), every mip level softpipe reads, and the sampler state by enumerant name."""
    path = f"textures/{name}.npz"
    levels = texture.levels
    arrays: dict[str, Any] = {f"level{k}": level for k, level in enumerate(levels)}
    np.savez(folder / path, **arrays)
    return {"file": path, "kind": "cube" if isinstance(texture, CubeMap) else "2d",
            "levels": len(levels), "wrap_s": enum_name(texture.wrap_s),
            "wrap_t": enum_name(texture.wrap_t), "min_filter": enum_name(texture.min_filter),
            "mag_filter": enum_name(texture.mag_filter),
            "seamless": bool(getattr(texture, "seamless", False)),
            "lod_bias": texture.lod_bias}


def _write_programs(scene: Scene, folder: Path) -> dict[str, Any]:
    entries = {}
    for name, program in build_programs(scene).items():
        spec = scene.programs[name]
        entry: dict[str, Any] = {"factory": spec.factory, "kwargs": plain(dict(spec.kwargs))}
        if program.glsl is not None:
            (folder / f"programs/{name}.vert").write_text(program.glsl.vertex_source)
            (folder / f"programs/{name}.frag").write_text(program.glsl.fragment_source)
            entry["glsl"] = {"vertex": f"programs/{name}.vert",
                             "fragment": f"programs/{name}.frag"}
        entries[name] = entry
    return entries


def load_scene(folder: Path) -> tuple[Scene, Rendering]:
    """The :class:`~softpipe.oracle.scene.Scene` and reference of the bundle in
    ``folder``; a missing or malformed file raises :class:`BundleError` naming the scene
    and the file."""
    label = folder.name
    description = _read_json(folder / "scene.json", label)
    label = description.get("name", label)
    try:
        meshes = {name: Mesh(**_read_npz(folder / path, label))
                  for name, path in description["meshes"].items()}
        textures = {name: _texture(folder, entry, label)
                    for name, entry in description["textures"].items()}
        programs = {name: ProgramSpec(entry["factory"], entry["kwargs"])
                    for name, entry in description["programs"].items()}
        scene = Scene(description["name"], description["description"],
                      tuple(description["probes"]), description["width"],
                      description["height"], tuple(tuple(call) for call in description["calls"]),
                      meshes, textures, programs, description["samples"])
        rgb8 = read_variant_image(folder / description["reference"]["rgb8"], label,
                                  description["width"], description["height"])
        rgba32f = _read_npy(folder / description["reference"]["rgba32f"], label)
    except (KeyError, TypeError, ValueError) as error:
        if isinstance(error, BundleError):
            raise
        raise BundleError(f"{label}: scene.json: {error}") from None
    if rgba32f.shape != (scene.height, scene.width, 4) or rgba32f.dtype != np.float32:
        raise BundleError(f"{label}: reference.npy: expected {scene.width}x{scene.height} "
                          f"RGBA float32, got {rgba32f.dtype} {rgba32f.shape}")
    return scene, Rendering(rgb8, rgba32f)


def _texture(folder: Path, entry: dict, label: str) -> Texture2D | CubeMap:
    level0 = _read_npz(folder / entry["file"], label)["level0"]
    filters: dict[str, Any] = {key: getattr(sp.constants, entry[key])
                               for key in ("min_filter", "mag_filter")}
    filters["lod_bias"] = entry["lod_bias"]
    if entry["kind"] == "cube":
        return CubeMap(level0, seamless=entry["seamless"], **filters)
    return Texture2D(level0, wrap_s=getattr(sp.constants, entry["wrap_s"]),
                     wrap_t=getattr(sp.constants, entry["wrap_t"]), **filters)


def _read_json(path: Path, label: str) -> dict:
    try:
        return json.loads(path.read_text())
    except OSError as error:
        raise BundleError(f"{label}: {path.name}: cannot read ({error.strerror})") from None
    except json.JSONDecodeError as error:
        raise BundleError(f"{label}: {path.name}: not JSON ({error})") from None


def _read_npz(path: Path, label: str) -> dict[str, np.ndarray]:
    try:
        with np.load(path, allow_pickle=False) as archive:
            return {key: archive[key] for key in archive.files}
    except (OSError, ValueError) as error:
        raise BundleError(f"{label}: {path.relative_to(path.parent.parent)}: cannot read "
                          f"({error})") from None


def _read_npy(path: Path, label: str) -> np.ndarray:
    try:
        return np.load(path, allow_pickle=False)
    except (OSError, ValueError) as error:
        raise BundleError(f"{label}: {path.name}: cannot read ({error})") from None


def read_variant_image(path: Path, label: str, width: int, height: int) -> np.ndarray:
    """An image file (PNG or any 8-bit format Pillow reads, RGB or RGBA, top row first) as
    (H, W, 3) uint8; a missing file, another size or another depth is a
    :class:`BundleError` naming the scene."""
    try:
        image = read_image(path.name, path)
    except ValueError as error:
        raise BundleError(f"{label}: {error}") from None
    if image.dtype != np.uint8:
        raise BundleError(f"{label}: {path.name}: expected 8 bits per channel, got "
                          f"{image.dtype}")
    if image.shape[:2] != (height, width):
        raise BundleError(f"{label}: {path.name}: expected {width}x{height} pixels, got "
                          f"{image.shape[1]}x{image.shape[0]}")
    return np.ascontiguousarray(image[..., :3])
