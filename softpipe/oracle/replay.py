"""Draw a :class:`~softpipe.oracle.scene.Scene`: its calls, in order, on a new Context of
softpipe's pipeline or of any other device (the GL one, for a GLSL variant)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

import softpipe as sp
from softpipe.programs import Program
from softpipe.programs.glsl import GLSLProgram

from .scene import Scene, call_arguments


@dataclass(frozen=True)
class Rendering:
    """What a scene leaves in the framebuffer, top row first (as ``read_pixels``): the
    colours as 8-bit RGB (what the check compares: alpha is not part of the picture) and
    the buffer as float32 RGBA."""

    rgb8: np.ndarray                   # (H, W, 3) uint8
    rgba32f: np.ndarray                # (H, W, 4) float32


def build_programs(scene: Scene) -> dict[str, Program]:
    """Every program of ``scene``, built from its recipe."""
    return {name: spec.build() for name, spec in scene.programs.items()}


def render(scene: Scene, device: Callable | None = None,
           programs: Mapping[str, Program | GLSLProgram] | None = None,
           on_draw: Callable[[sp.Context, Mapping], None] | None = None) -> Rendering:
    """Replay ``scene`` on a new ``width`` x ``height`` Context of ``device`` (softpipe's
    pipeline by default). ``programs`` replaces programs of the scene by name (a GLSL
    variant's shaders, for the GL device); the others are built from their recipes.
    ``on_draw(ctx, draw)`` is called just before each draw (the export reads the
    resolved state there)."""
    chosen: dict[str, Program | GLSLProgram] = dict(build_programs(scene))
    chosen.update(programs or {})
    ctx = sp.Context(scene.width, scene.height, samples=scene.samples, device=device)
    try:
        for index, (name, *arguments) in enumerate(scene.calls):
            if name == "draw":
                draw = arguments[0]
                program = draw.get("program")
                if on_draw is not None:
                    on_draw(ctx, draw)
                ctx.draw(scene.meshes[draw["mesh"]],
                         None if program is None else chosen[program],
                         uniforms=draw.get("uniforms") or None,
                         textures={key: scene.textures[value]
                                   for key, value in draw.get("textures", {}).items()},
                         label=draw.get("label"))
            else:
                getattr(ctx, name)(*call_arguments(f"{scene.name}: calls[{index}]",
                                                   arguments))
        ctx.finish()
        return Rendering(ctx.read_pixels()[..., :3].copy(), ctx.read_pixels_float())
    finally:
        ctx.release()
