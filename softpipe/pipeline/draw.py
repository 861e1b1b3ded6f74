"""The draw driver: one clear or one draw through the pipeline, from a frozen snapshot of
the GL state.

A draw runs the stages in order, each reading what the one before returned:

    run_vertex_stage (vertex.py)  -> clip positions and varyings per vertex
    clip_triangles (clip.py)      -> triangles inside the guard band, w > 0
    setup_triangles (setup.py)    -> window-space edge functions, planes, boxes
    rasterize (raster.py)         -> the fragment loop into the framebuffer

:class:`DrawState` is everything a draw or a clear reads from the GL state, made once
per call by :func:`draw_state` from the Context's state objects (copies, so a later GL
call cannot change a draw in flight). A :class:`~softpipe.pipeline.trace.PixelTrace`,
when tracing is on, observes the call: the driver tells it of the call and hands the
traced loop its arrays; nothing of it exists for an untraced draw.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from copy import copy
from dataclasses import dataclass

import numpy as np

from ..constants import COLOR_BUFFER_BIT, DEPTH_BUFFER_BIT, STENCIL_BUFFER_BIT
from ..mesh import Mesh
from ..programs.program import FragmentProgram, Program
from ..state import ClearValues, FragmentOps, Rasterization
from ..textures.texture import Sampled
from ..validation import finite_scalar, real_array
from .clip import clip_triangles, guard_band
from .framebuffer import Framebuffer
from .raster import rasterize
from .samples import sample_offsets
from .setup import setup_triangles
from .trace import PixelTrace
from .vertex import run_vertex_stage


@dataclass(frozen=True)
class DrawState:
    """The GL state one clear or draw reads, frozen when the call is issued.

    - ``ops``: the per-fragment state (stencil, depth, blend, masks, scissor).
    - ``raster``: viewport, depth range, culling, polygon offset.
    - ``bounds``: (x0, y0, x1, y1), x1 and y1 exclusive: the pixels a draw may write, the
      framebuffer cut by the viewport and (if enabled) the scissor box.
    - ``clear_bounds``: the same without the viewport, which glClear ignores.
    """

    ops: FragmentOps
    raster: Rasterization
    bounds: tuple[int, int, int, int]
    clear_bounds: tuple[int, int, int, int]


def draw_state(ops: FragmentOps, raster: Rasterization, width: int, height: int) -> DrawState:
    """The snapshot of the state objects ``ops`` and ``raster`` for a ``width`` x
    ``height`` framebuffer."""
    scissor = [ops.scissor] if ops.scissor_test else []
    return DrawState(ops=copy(ops), raster=copy(raster),
                     bounds=_intersection(width, height, [raster.viewport, *scissor]),
                     clear_bounds=_intersection(width, height, scissor))


def _intersection(width: int, height: int, boxes) -> tuple[int, int, int, int]:
    """x0, y0, x1, y1 (exclusive) of the framebuffer cut by each (x, y, w, h) box; an
    empty box (x1 = x0 or y1 = y0) where they do not meet."""
    x0, y0, x1, y1 = 0, 0, width, height
    for bx, by, bw, bh in boxes:
        x0, y0 = max(x0, bx), max(y0, by)
        x1, y1 = min(x1, bx + bw), min(y1, by + bh)
    x0, y0 = min(x0, width), min(y0, height)              # a box beyond the buffer
    return x0, y0, max(x0, x1), max(y0, y1)


def run_clear(framebuffer: Framebuffer, mask: int, values: ClearValues,
              state: DrawState, trace: PixelTrace | None = None) -> None:
    """glClear(mask) with the clear ``values`` ("color", "depth", "stencil"): inside the
    scissor box, through the colour, depth and stencil write masks."""
    x0, y0, x1, y1 = state.clear_bounds
    region = (slice(y0, y1), slice(x0, x1))
    ops = state.ops
    if mask & COLOR_BUFFER_BIT:
        framebuffer.clear_color(values["color"], ops.color_mask, region)
    if mask & DEPTH_BUFFER_BIT and ops.depth_mask:
        framebuffer.clear_depth(values["depth"], region)
    if mask & STENCIL_BUFFER_BIT:
        framebuffer.clear_stencil(values["stencil"], ops.stencil_write_mask, region)
    if trace is not None:
        trace.record_clear(trace.begin_clear(mask, values, ops), framebuffer, region)


def run_draw(framebuffer: Framebuffer, mesh: Mesh, program: Program,
             uniforms: Mapping[str, object], textures: Mapping[str, object] | None,
             state: DrawState, trace: PixelTrace | None = None,
             label: str | None = None) -> dict[str, float]:
    """Draw ``mesh`` with ``program`` into ``framebuffer``: vertex -> clip -> setup ->
    raster. ``uniforms`` are all the vertex program receives (built-in ones included);
    the fragment program gets those it declares and its ``textures``, checked here
    before any stage runs. Returns the wall time of each stage in seconds."""
    times = {}
    start = time.perf_counter()
    fragment_uniforms = bind_uniforms(program.fragment, uniforms)
    fragment_textures = bind_textures(program.fragment, textures)
    vertices = run_vertex_stage(program.vertex, mesh.attributes(), uniforms, program.fragment)
    times["vertex"] = time.perf_counter() - start

    start = time.perf_counter()
    viewport = state.raster.viewport
    clip_positions = vertices[:, :4]
    vertices, triangles, source = clip_triangles(vertices, mesh.triangles,
                                                 guard_band(viewport[2], viewport[3]))
    times["clip"] = time.perf_counter() - start

    start = time.perf_counter()
    multisample = state.raster.multisample
    setup = setup_triangles(vertices, triangles, state,
                            sample_offsets(framebuffer.samples, multisample))
    times["setup"] = time.perf_counter() - start

    start = time.perf_counter()
    if trace is None:
        if len(setup):
            rasterize(framebuffer, setup, state.ops, program.fragment, fragment_uniforms,
                      fragment_textures, multisample=multisample)
    else:
        call = trace.begin_draw(label, state.ops, state.raster, program.fragment.name,
                                len(mesh.triangles))
        if len(setup):
            arrays = trace.loop_arrays(setup.bbox)
            rasterize(framebuffer, setup, state.ops, program.fragment, fragment_uniforms,
                      fragment_textures, arrays)
            primitive = setup.primitive if source is None else source[setup.primitive]
            trace.record_draw(call, *arrays[1:], primitive, clip_positions,
                              mesh.triangles, viewport)
    times["raster"] = time.perf_counter() - start
    return times


def bind_uniforms(fragment: FragmentProgram, uniforms: Mapping[str, object]) -> tuple:
    """The fragment program's uniforms, in its order, as float64 scalars or read-only
    float64 copies of arrays (a program cannot write into the caller's array, as GLSL
    cannot assign a uniform), each of the shape the program declared (if it declared
    one): compiled code reads them unchecked, so nothing else may reach it."""
    values: list[float | np.ndarray] = []
    for name, shape in fragment.uniform_shapes.items():
        if name not in uniforms:
            raise ValueError(f"uniforms: fragment program {fragment.name} needs {name!r}")
        label = f"uniforms[{name!r}]"
        array = real_array(label, uniforms[name])
        if shape is not None and array.shape != shape:
            raise ValueError(f"{label}: fragment program {fragment.name} reads "
                             f"shape {shape}, got {array.shape}")
        if array.ndim == 0:
            values.append(finite_scalar(label, array[()]))
            continue
        array = array.astype(np.float64)                      # always a copy
        if not np.all(np.isfinite(array)):
            raise ValueError(f"{label}: must be finite")
        array.flags.writeable = False
        values.append(array)
    return tuple(values)


def bind_textures(fragment: FragmentProgram, textures: Mapping[str, object] | None) -> tuple:
    """The fragment program's textures, in its order, as the sampler tuples of
    :class:`softpipe.textures.Texture2D` / :class:`~softpipe.textures.CubeMap` objects
    (views of their one store: nothing is copied per draw). Those objects validated
    their texels when made, so nothing unchecked reaches Numba."""
    textures = {} if textures is None else textures
    if not isinstance(textures, Mapping):
        raise TypeError(f"textures: expected a mapping of names to textures, "
                        f"got {type(textures).__name__}")
    values = []
    for name in fragment.textures:
        if name not in textures:
            raise ValueError(f"textures: fragment program {fragment.name} needs {name!r}")
        texture = textures[name]
        if not isinstance(texture, Sampled):
            raise TypeError(f"textures[{name!r}]: expected a softpipe.textures.Texture2D "
                            f"or CubeMap, got {type(texture).__name__}")
        values.append(texture.sampler())
    return tuple(values)
