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
    colours as 8-bit RGB (what the check compares: alpha is not part of the picture), the
    buffer as float32 RGBA and, from :func:`render`, the pixels its draws covered.

    ``coverage`` is True where the colour (RGBA float) differs from what the last clear of
    the colour buffer left, or the depth from what the last clear of the depth buffer
    left: a draw wrote there. (A draw that writes exactly the clear colour with the depth
    test off, or depth masked, is not seen; none of the scenes does.) None for a
    reference read from a bundle.
    """

    rgb8: np.ndarray                   # (H, W, 3) uint8
    rgba32f: np.ndarray                # (H, W, 4) float32
    coverage: np.ndarray | None = None  # (H, W) bool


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
    cleared: dict[int, np.ndarray] = {}  # buffer bit: what its last clear left
    try:
        for index, (name, *arguments) in enumerate(scene.calls):
            if name == "draw":
                draw = arguments[0]
                program = draw.get("program")
                if on_draw is not None:
                    on_draw(ctx, draw)
                # the GL device draws a GLSLProgram too (Context.draw hands it on)
                ctx.draw(scene.meshes[draw["mesh"]],
                         None if program is None else chosen[program],  # type: ignore[arg-type]
                         uniforms=draw.get("uniforms") or None,
                         textures={key: scene.textures[value]
                                   for key, value in draw.get("textures", {}).items()},
                         label=draw.get("label"))
            else:
                values = call_arguments(f"{scene.name}: calls[{index}]", arguments)
                getattr(ctx, name)(*values)
                if name == "clear":
                    cleared.update(_cleared(ctx, values[0]))
        ctx.finish()
        colour, depth = ctx.read_pixels_float(), ctx.read_depth()
        coverage = np.zeros(colour.shape[:2], dtype=bool)
        for bit, now in ((sp.constants.COLOR_BUFFER_BIT, colour),
                         (sp.constants.DEPTH_BUFFER_BIT, depth)):
            if bit in cleared:
                changed = now != cleared[bit]
                coverage |= changed.any(axis=2) if changed.ndim == 3 else changed
        return Rendering(ctx.read_pixels()[..., :3].copy(), colour, coverage)
    finally:
        ctx.release()


def _cleared(ctx: sp.Context, mask: int) -> dict[int, np.ndarray]:
    """The colour and depth buffers that ``clear(mask)`` just cleared, read back."""
    read = {sp.constants.COLOR_BUFFER_BIT: ctx.read_pixels_float,
            sp.constants.DEPTH_BUFFER_BIT: ctx.read_depth}
    return {bit: reader() for bit, reader in read.items() if mask & bit}
