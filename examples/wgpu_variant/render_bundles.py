"""Render an exported golden-scene suite with the WGSL reflection program (wgpu-py).

    python examples/wgpu_variant/render_bundles.py EXPORT_DIR OUT_DIR

reads EXPORT_DIR/manifest.json and each scene's bundle (scene.json, meshes and textures
as .npz) and writes OUT_DIR/<scene>.png (RGB, top row first) for every scene it can
draw: each draw's program the reflection program with a cube map (R per vertex or per
fragment), with the state this renderer follows (below). Every other scene is skipped
and named with the reason. Needs only NumPy, imageio and wgpu; not softpipe.

Then ``python -m softpipe.oracle check --images OUT_DIR`` compares the images with
softpipe's references.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import imageio.v3 as iio
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import wgpu_reflection as wr  # noqa: E402  (beside this script)

GL_LESS, GL_BACK, GL_CCW = 0x0201, 0x0405, 0x0901

STATE_FOLLOWED = {  # (ops or raster, key): the value the renderer draws with
    ("ops", "scissor_test"): False, ("ops", "stencil_test"): False, ("ops", "blend"): False,
    ("ops", "depth_func"): GL_LESS, ("ops", "depth_mask"): True,
    ("ops", "color_mask"): [True, True, True, True], ("raster", "cull_face"): GL_BACK,
    ("raster", "front_face"): GL_CCW, ("raster", "polygon_offset_fill"): False,
    ("raster", "depth_range"): [0.0, 1.0]}
CALLS_FOLLOWED = {"clear_color", "clear_depth", "clear", "enable", "disable", "matrix_mode",
                  "load_identity", "perspective", "frustum", "ortho", "look_at", "translate",
                  "rotate", "scale", "load_matrix", "mult_matrix", "push_matrix",
                  "pop_matrix", "draw"}
"""The calls whose effect the draws' resolved uniforms and state carry, and the clears."""


class Unsupported(Exception):
    """A scene this renderer does not draw; the message says why."""


def _texture(folder: Path, entry: dict, kind: str) -> wr.Texture:
    if entry["kind"] != kind:
        raise Unsupported(f"texture {entry['file']} is {entry['kind']}, the program needs "
                          f"{kind}")
    with np.load(folder / entry["file"], allow_pickle=False) as archive:
        levels = [archive[f"level{k}"] for k in range(entry["levels"])]
    return wr.Texture(levels, wr.GL_NAMES[entry["min_filter"]],
                      wr.GL_NAMES[entry["mag_filter"]], wr.GL_NAMES[entry["wrap_s"]],
                      wr.GL_NAMES[entry["wrap_t"]], bool(entry["seamless"]))


def _mesh(path: Path) -> dict[str, np.ndarray]:
    """The mesh's attributes as the vertex program receives them (softpipe.Mesh's
    defaults: w = 1, normal (0, 0, 1), texcoord (0, 0))."""
    with np.load(path, allow_pickle=False) as archive:
        arrays = {key: archive[key] for key in archive.files}
    positions = arrays["positions"].astype(np.float64)
    n = len(positions)
    if positions.shape[1] == 3:
        positions = np.concatenate([positions, np.ones((n, 1))], axis=1)
    return {"positions": positions,
            "normals": arrays.get("normals", np.tile([0.0, 0.0, 1.0], (n, 1))),
            "texcoords": arrays.get("texcoords", np.zeros((n, 2))),
            "triangles": arrays["triangles"]}


def _clear_color(description: dict) -> tuple[float, ...]:
    """The colour of the scene's one clear, which must come before every draw."""
    color, clears, drawn = (0.0, 0.0, 0.0, 0.0), 0, False
    for name, *arguments in description["calls"]:
        if name not in CALLS_FOLLOWED:
            raise Unsupported(f"the call {name} is not followed")
        if name == "clear_color":
            color = tuple(float(a) for a in arguments)
        elif name == "clear_depth" and arguments[0] != 1.0:
            raise Unsupported("a depth clear value other than 1")
        elif name == "clear":
            clears += 1
            if drawn or clears > 1 or set(arguments[0].split("|")) != {"COLOR_BUFFER_BIT",
                                                                       "DEPTH_BUFFER_BIT"}:
                raise Unsupported("clears other than one of colour and depth before the draws")
        drawn |= name == "draw"
    return color


def scene_draws(folder: Path, description: dict) -> list[wr.Draw]:
    """The scene's draws for :class:`wgpu_reflection.ReflectionRenderer`; raises
    :class:`Unsupported` for a scene it cannot draw as softpipe does."""
    if description["samples"] != 1:
        raise Unsupported(f"{description['samples']} samples per pixel")
    draws = []
    for draw in description["draws"]:
        spec = description["programs"].get(draw["program"]) if draw["program"] else None
        kwargs = spec["kwargs"] if spec else {}
        if (spec is None or spec["factory"] != "reflection_program"
                or kwargs.get("environment", "cube") != "cube"
                or kwargs.get("vertex_indices", False)):
            raise Unsupported(f"draw {draw['label']!r}: program "
                              f"{spec['factory'] if spec else 'fixed-function'} {kwargs}, "
                              f"not the reflection program with a cube map")
        for (group, key), value in STATE_FOLLOWED.items():
            if draw[group][key] != value:
                raise Unsupported(f"draw {draw['label']!r}: {key} = {draw[group][key]}")
        if draw["raster"]["viewport"] != [0, 0, description["width"], description["height"]]:
            raise Unsupported(f"draw {draw['label']!r}: a viewport other than the window")
        uniforms, textures = draw["uniforms"], draw["textures"]
        mesh = _mesh(folder / description["meshes"][draw["mesh"]])
        draws.append(wr.Draw(
            **mesh, modelViewProj=np.array(uniforms["modelViewProj"]),
            modelToWorld=np.array(uniforms["modelToWorld"]),
            eyePositionW=np.array(uniforms["eyePositionW"]),
            reflectivity=float(uniforms["reflectivity"]),
            decal=_texture(folder, description["textures"][textures["decalMap"]], "2d"),
            environment=_texture(folder, description["textures"][textures["environmentMap"]],
                                 "cube"),
            per_fragment=bool(kwargs.get("per_fragment", False)),
            cull=bool(draw["raster"]["cull_face_enabled"]),
            depth_test=bool(draw["ops"]["depth_test"])))
    return draws


def render_bundles(export: Path, out: Path, renderer: wr.ReflectionRenderer | None = None
                   ) -> tuple[list[str], dict[str, str]]:
    """Render every scene of the export it can into ``out``; returns the scenes drawn and
    the skipped ones with their reasons."""
    manifest = json.loads((export / "manifest.json").read_text())
    renderer = renderer or wr.ReflectionRenderer()
    out.mkdir(parents=True, exist_ok=True)
    drawn, skipped = [], {}
    for entry in manifest["scenes"]:
        folder = export / entry["folder"]
        description = json.loads((folder / "scene.json").read_text())
        try:
            draws = scene_draws(folder, description)
            clear_color = _clear_color(description)
        except Unsupported as reason:
            skipped[entry["name"]] = str(reason)
            continue
        image = renderer.render(description["width"], description["height"], draws,
                                clear_color)
        iio.imwrite(out / f"{entry['name']}.png", image[..., :3])
        drawn.append(entry["name"])
    return drawn, skipped


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("export", type=Path, help="a folder written by softpipe.oracle export")
    parser.add_argument("out", type=Path, help="the folder for <scene>.png")
    args = parser.parse_args(argv)
    if not (args.export / "manifest.json").is_file():
        parser.error(f"{args.export}: no manifest.json (not an exported suite)")
    if args.out.exists() and not args.out.is_dir():
        parser.error(f"{args.out}: exists and is not a folder")
    try:
        renderer = wr.ReflectionRenderer()
    except wr.WgpuUnavailableError as error:
        parser.error(str(error))
    print(f"wgpu on {wr.adapter_description(renderer.device)}")
    drawn, skipped = render_bundles(args.export, args.out, renderer)
    for name in drawn:
        print(f"rendered {name}")
    for name, reason in skipped.items():
        print(f"skipped {name}: {reason}")


if __name__ == "__main__":
    main()
