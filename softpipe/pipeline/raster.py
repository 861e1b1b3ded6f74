"""Stage 4, the fragment loop: a Numba kernel generated per fragment program and state.

Why generated: the fragment program must be compiled *into* the loop (a call through a
function pointer measured 1.1-1.6x slower on a 2-core machine), and a disabled test must
cost nothing. So ``LOOP_TEMPLATE`` is filled in with the program's import and call,
the enabled features as module constants (``DEPTH_TEST = False``) and the fragment
state read from ``ops`` by the indices of ``OPS_LAYOUT``, written to
a file in the compile cache (:func:`softpipe.compile_cache.cache_dir`, named with the hash
of all softpipe sources) and imported; Numba folds the constant
branches away and caches the machine code (keyed the same way), so a second process
loads it instead of compiling. Programs that cannot be imported by module and name (defined
in ``__main__`` or a notebook) get the same loop compiled in memory.

The loop runs over 64x64 screen tiles in parallel (``prange``; tiles own disjoint
pixels, so threads never race), and within a tile over its triangles in primitive
order, so results are the same for any thread count. Per row of a triangle's bounding
box it solves the three integer edge inequalities for the covered span (exact integer
division, so the span is exactly the centres with E_k >= bias_k), then per centre:

1. screen-space barycentrics b_k from the setup's planes (the unsnapped triangle), and
   window depth, linear in screen space: z = z_0 + b_1 (z_1 - z_0) + b_2 (z_2 - z_0);
2. stencil test, depth test, stencil update, depth write (GL 2.1 section 4.1.5-4.1.6);
3. only for a fragment that passed and when some colour channel is writable:
   perspective-correct varyings v = sum_k (b_k / w_k) v_k / sum_k (b_k / w_k), the
   fragment program, clamping to [0, 1] (unless the framebuffer is float; without
   blending the conversion to 8 bits is the clamp), blending,
   the colour-masked write.

Running the tests before the program is GL's "early" fragment test order; it gives the
same result because softpipe's fragment programs cannot discard or write depth.

A multisample framebuffer (``Context(samples=N)``) gets other row code,
``SAMPLE_ROWS``: the edge, stencil and depth tests per sample at the positions of
``softpipe.pipeline.samples``, the program once per pixel at its centre, the write of
every sample that passed. The one-sample rows, ``PIXEL_ROWS``, are unchanged by it.

Tracing (the pixel history, ``Context.trace_pixels``) is one more compile-time feature:
its code (``TRACE_BEFORE``, ``TRACE_AFTER``, ...) is inserted into the template
only for a traced loop; an untraced loop holds no trace code at all.

``rasterize`` is the stage's entry point: it bins the triangles into tiles, packs
the fragment state (``pack_ops``) and calls the loop with its argument list.
"""

from __future__ import annotations

import hashlib
import importlib.util
import logging
import os
import re
import sys
import textwrap
from collections import OrderedDict
from dataclasses import asdict, dataclass

import numpy as np
from numba import njit
from numba.core.errors import TypingError

from ..compile_cache import (
    SOURCES_HASH,
    compiled_loops,
    warn_cache_file,
    writable_cache_dir,
)
from ..errors import FragmentProgramError
from ..programs.program import FragmentProgram
from ..state import FragmentOps
from .framebuffer import Framebuffer
from .samples import sample_offsets
from .setup import SUBPIXEL, SetupTriangles

TILE_SIZE = 64

_LOG = logging.getLogger("softpipe")

OPS_LAYOUT = ("depth_func", "stencil_func", "stencil_ref", "stencil_value_mask",
              "stencil_fail", "stencil_depth_fail", "stencil_depth_pass", "stencil_write_mask",
              "blend_src_rgb", "blend_dst_rgb", "blend_src_alpha", "blend_dst_alpha",
              "color_mask_r", "color_mask_g", "color_mask_b", "color_mask_a")
"""The int64 ``ops`` array the loop reads, entry by entry: the :class:`FragmentOps` field
of that name (``color_mask_r`` is ``color_mask[0]``). ``pack_ops`` packs it, and
``LOOP_TEMPLATE``, written with these names as GL would (``stencil_func``), reads each
as ``ops[i]`` at its index in this list: :func:`loop_source` puts in the indices. Not as
locals unpacked once: the parallel loop then keeps 16 more values live, which measured 8 %
slower on the lecture's per-fragment reflection at 1024x768 (loads from ``ops`` stay in
the L1 cache)."""

TRACE_LAYOUT = ("triangle", "depth", "depth_before", "depth_after", "stencil_before",
                "stencil_after", "stencil_passed", "depth_passed",
                *(f"color_before_{c}" for c in "rgba"), *(f"program_color_{c}" for c in "rgba"),
                *(f"color_after_{c}" for c in "rgba"))
"""Meaning of each float64 field of a record in ``trace_log``: ``triangle`` indexes the
setup's triangles; the fragment program's colour is computed also for a fragment that
failed a test or was colour-masked, so the history can show what it would have been.
The traced loop's code names each field by its index in this list."""

_TRACE_FIELD = {name.removesuffix("_r"): i for i, name in enumerate(TRACE_LAYOUT)
                if not name.endswith(("_g", "_b", "_a"))}
"""The trace code's ``{field}`` placeholders: each scalar field's index, and for each RGBA
block (``color_before``, ``program_color``, ``color_after``) the index of its red entry."""


@dataclass(frozen=True)
class LoopFeatures:
    """The compile-time switches of a fragment loop: each one off removes its code."""

    depth_test: bool
    depth_write: bool
    stencil_test: bool
    blend: bool
    color_write: bool
    all_channels: bool
    hdr: bool
    samples: int = 1
    multisample: bool = True


def loop_features(ops: FragmentOps, hdr: bool, samples: int = 1,
                  multisample: bool = True) -> LoopFeatures:
    """The switches a draw with fragment state ``ops`` needs: a depth write only under the
    depth test (GL writes depth only for fragments that passed it), blending only when a
    channel can be written; ``samples`` per pixel and, with more than one, whether
    GL_MULTISAMPLE is on (one sample ignores it, as GL does)."""
    color_write = any(ops.color_mask)
    return LoopFeatures(depth_test=ops.depth_test, depth_write=ops.depth_mask and ops.depth_test,
                        stencil_test=ops.stencil_test, blend=ops.blend and color_write,
                        color_write=color_write, all_channels=all(ops.color_mask), hdr=hdr,
                        samples=samples, multisample=multisample or samples == 1)


def pack_ops(ops: FragmentOps) -> np.ndarray:
    """The ``ops`` array of ``OPS_LAYOUT`` from the fragment state."""
    def value(name: str) -> int:
        if name.startswith("color_mask_"):
            return ops.color_mask["rgba".index(name[-1])]
        return getattr(ops, name)
    return np.array([value(name) for name in OPS_LAYOUT], dtype=np.int64)


LOOP_TEMPLATE = """\
\"\"\"Generated by softpipe.pipeline.raster for {description}; delete to rebuild.\"\"\"
import numpy as np
from numba import njit, prange

from softpipe.pipeline.fragment_ops import blend, compare, stencil_apply, to_unorm8
from softpipe.pipeline.raster import span
from softpipe.textures.borrowed import borrowed_sampler
{program_import}
{features}
STEP = {step}
HALF = {half}
COLOR_MASK = {color_mask}
{sample_positions}
{checked_program}

@njit(parallel=True, cache={cache}, fastmath={{"contract"}}, error_model="numpy")
def rasterize(tiles_x, tile_size, tiles, tile_start, tile_tris, corners, edges, bias, bbox,
              plane, depth_offset, z, inv_w, vary, color, depth, stencil, ops, blend_color,
              uniforms, textures{trace_parameters}{check_parameters}):
    {unpack_textures}
    height, width = color.shape[0], color.shape[1]
    for i in prange(tiles.shape[0]):
        tile = tiles[i]
        tx0 = (tile % tiles_x) * tile_size
        ty0 = (tile // tiles_x) * tile_size
        tx1 = min(tx0 + tile_size, width) - 1
        ty1 = min(ty0 + tile_size, height) - 1
        src = np.zeros(4)
        dst = np.zeros(4)
        {sample_arrays}
        for k in range(tile_start[tile], tile_start[tile + 1]):
            {skip_failed}
            t = tile_tris[k]
            x0 = max(bbox[t, 0], tx0)
            y0 = max(bbox[t, 1], ty0)
            x1 = min(bbox[t, 2], tx1)
            y1 = min(bbox[t, 3], ty1)
            if x0 > x1 or y0 > y1:
                continue
            a0, b0, c0 = edges[t, 0, 0], edges[t, 0, 1], edges[t, 0, 2]
            a1, b1, c1 = edges[t, 1, 0], edges[t, 1, 1], edges[t, 1, 2]
            a2, b2, c2 = edges[t, 2, 0], edges[t, 2, 1], edges[t, 2, 2]
            g0, g1, g2 = bias[t, 0], bias[t, 1], bias[t, 2]
            ox, oy = plane[t, 0], plane[t, 1]
            b1x, b1y, b2x, b2y = plane[t, 2], plane[t, 3], plane[t, 4], plane[t, 5]
            k0, k1, k2 = corners[t, 0], corners[t, 1], corners[t, 2]
            z0 = z[k0] + depth_offset[t]
            z1 = z[k1] + depth_offset[t]
            z2 = z[k2] + depth_offset[t]
            iw0, iw1, iw2 = inv_w[k0], inv_w[k1], inv_w[k2]
            {hoist}
            s0, s1, s2 = a0 * STEP, a1 * STEP, a2 * STEP
            {rows}
"""
"""The fragment loop, to the rows of one triangle in one tile (``PIXEL_ROWS``, or
``SAMPLE_ROWS`` for a multisample framebuffer). Each ``{name}`` alone on a line is
filled by :func:`fill` with code indented to the placeholder's column (an empty piece
removes the line); the others are filled by ``str.format``."""

ROW_EDGES = """\
py = y * STEP + HALF
px = x0 * STEP + HALF
e0 = a0 * px + b0 * py + c0
e1 = a1 * px + b1 * py + c1
e2 = a2 * px + b2 * py + c2
"""
"""The three edge functions at the centre of the row's first pixel (x0, y)."""

PIXEL_ROWS = """\
for y in range(y0, y1 + 1):
    {row_edges}
    # The covered span of this row: e_k + s_k (x - x0) >= g_k for each edge.
    xs, xe = x0, x1
    xs, xe = span(e0, s0, g0, x0, xs, xe)
    xs, xe = span(e1, s1, g1, x0, xs, xe)
    xs, xe = span(e2, s2, g2, x0, xs, xe)
    dy = y + 0.5 - oy
    dx = xs + 0.5 - ox
    w1 = b1x * dx + b1y * dy
    w2 = b2x * dx + b2y * dy
    for x in range(xs, xe + 1):
        w0 = 1.0 - w1 - w2
        zs = np.float32(min(max(z0 + w1 * (z1 - z0) + w2 * (z2 - z0), 0.0), 1.0))
        {trace_before}
        {tests}
        if passed and COLOR_WRITE:
            {shade}
            {clamp}
            {write}
        {trace_after}
        w1 += b1x
        w2 += b2x
"""
"""One sample per pixel, at its centre: per row the exactly covered span, per pixel the
tests, the program and the write."""

SAMPLE_ROWS = """\
zx = b1x * (z1 - z0) + b2x * (z2 - z0)
zy = b1y * (z1 - z0) + b2y * (z2 - z0)
# E_k at sample m = E_k at the pixel centre + A_k dx_m + B_k dy_m (exact integers)
reach0 = reach1 = reach2 = -(1 << 62)
for m in range(SAMPLES):
    edge_offset[0, m] = a0 * SAMPLE_DX[m] + b0 * SAMPLE_DY[m]
    edge_offset[1, m] = a1 * SAMPLE_DX[m] + b1 * SAMPLE_DY[m]
    edge_offset[2, m] = a2 * SAMPLE_DX[m] + b2 * SAMPLE_DY[m]
    reach0 = max(reach0, edge_offset[0, m])
    reach1 = max(reach1, edge_offset[1, m])
    reach2 = max(reach2, edge_offset[2, m])
for y in range(y0, y1 + 1):
    {row_edges}
    # The pixels of this row where some sample may be covered: each edge's span at
    # the sample farthest inside it.
    xs, xe = x0, x1
    xs, xe = span(e0 + reach0, s0, g0, x0, xs, xe)
    xs, xe = span(e1 + reach1, s1, g1, x0, xs, xe)
    xs, xe = span(e2 + reach2, s2, g2, x0, xs, xe)
    e0 += s0 * (xs - x0)
    e1 += s1 * (xs - x0)
    e2 += s2 * (xs - x0)
    dy = y + 0.5 - oy
    dx = xs + 0.5 - ox
    u1 = b1x * dx + b1y * dy
    u2 = b2x * dx + b2y * dy
    for x in range(xs, xe + 1):
        zc = z0 + u1 * (z1 - z0) + u2 * (z2 - z0)
        passed_mask = 0
        for m in range(SAMPLES):
            if (e0 + edge_offset[0, m] >= g0 and e1 + edge_offset[1, m] >= g1
                    and e2 + edge_offset[2, m] >= g2):
                zs = np.float32(min(max(zc + zx * OFFSET_X[m] + zy * OFFSET_Y[m], 0.0), 1.0))
                {tests}
                if passed:
                    passed_mask |= 1 << m
        if passed_mask != 0 and COLOR_WRITE:
            # shaded once, at the pixel centre (beyond the horizon of 1/w: at a sample)
            w1, w2 = u1, u2
            if (1.0 - w1 - w2) * iw0 + w1 * iw1 + w2 * iw2 <= 0.0:
                m = 0
                while not (passed_mask >> m) & 1:
                    m += 1
                w1 += b1x * OFFSET_X[m] + b1y * OFFSET_Y[m]
                w2 += b2x * OFFSET_X[m] + b2y * OFFSET_Y[m]
            w0 = 1.0 - w1 - w2
            {shade}
            {clamp}
            for c in range(4):
                fragment[c] = src[c]
                if not (BLEND or HDR):        # the same 8 bits for every sample
                    stored[c] = to_unorm8(src[c])
            blended = False
            for m in range(SAMPLES):
                if (passed_mask >> m) & 1:
                    if BLEND and not HDR:
                        # samples holding the colour the last one held blend to its result
                        if (blended and color[y, x, m, 0] == held[0]
                                and color[y, x, m, 1] == held[1]
                                and color[y, x, m, 2] == held[2]
                                and color[y, x, m, 3] == held[3]):
                            for c in range(4):
                                color[y, x, m, c] = stored[c]
                        else:
                            for c in range(4):
                                held[c] = color[y, x, m, c]
                                src[c] = fragment[c]
                            {write}
                            for c in range(4):
                                stored[c] = color[y, x, m, c]
                            blended = True
                    elif HDR:
                        for c in range(4):
                            src[c] = fragment[c]
                        {write}
                    else:
                        for c in range(4):
                            if ALL_CHANNELS or ops[COLOR_MASK + c]:
                                color[y, x, m, c] = stored[c]
        e0 += s0
        e1 += s1
        e2 += s2
        u1 += b1x
        u2 += b2x
"""
"""S samples per pixel (GL's multisample rasterization): per row the span of pixels where
a sample may be covered, per pixel each sample's three edge tests, per covered sample its
depth (the plane at the sample) and the tests; then, for a pixel with a sample that
passed, the program once at the centre and the write of every such sample (the 8 bits
converted once; a blend computed once for the samples that hold the same colour). The
pixel centre can lie outside the triangle (the varyings are extrapolated there, as on
GPUs); where it lies beyond the line 1/w = 0 the perspective weights would not exist, so
the first covered sample is shaded instead. The stencil and depth tests per sample keep
a stencil-clipped reflection exactly to the floor's samples."""

SAMPLE_ARRAYS = """\
fragment = np.zeros(4)
stored = np.zeros(4, dtype=np.uint8)
held = np.zeros(4, dtype=np.uint8)
edge_offset = np.empty((3, SAMPLES), dtype=np.int64)
"""

FRAGMENT_TESTS = """\
passed = True
s = np.uint8(0)
if STENCIL_TEST:
    s = stencil[{at}]
    if not compare(stencil_func, stencil_ref & stencil_value_mask,
                   s & stencil_value_mask):
        stencil[{at}] = stencil_apply(stencil_fail, s, stencil_ref,
                                      stencil_write_mask)
        passed = False
if passed and DEPTH_TEST:
    passed = compare(depth_func, zs, depth[{at}])
    if passed and DEPTH_WRITE:
        depth[{at}] = zs
    if STENCIL_TEST:
        op = stencil_depth_pass if passed else stencil_depth_fail
        stencil[{at}] = stencil_apply(op, s, stencil_ref, stencil_write_mask)
elif passed and STENCIL_TEST:
    stencil[{at}] = stencil_apply(stencil_depth_pass, s, stencil_ref,
                                  stencil_write_mask)
"""
"""Stencil test, depth test, stencil update and depth write of one pixel or sample
``{at}`` with window depth ``zs``; sets ``passed``."""

CLAMP = """\
if BLEND and not HDR:        # GL blends the clamped source
    for c in range(4):
        src[c] = min(max(src[c], 0.0), 1.0)
"""

COLOR_WRITE = """\
if BLEND:
    for c in range(4):
        dst[c] = color[{at}, c] if HDR else color[{at}, c] / 255.0
    blend(src, dst, blend_src_rgb, blend_dst_rgb, blend_src_alpha,
          blend_dst_alpha, blend_color, not HDR)
for c in range(4):
    if ALL_CHANNELS or ops[COLOR_MASK + c]:
        if HDR:
            color[{at}, c] = src[c]
        else:
            color[{at}, c] = to_unorm8(src[c])
"""
"""Blending with the stored colour of pixel or sample ``{at}`` and the masked write."""

SHADE = """\
q0 = w0 * iw0
q1 = w1 * iw1
q2 = w2 * iw2
qs = 1.0 / (q0 + q1 + q2)
q0 *= qs
q1 *= qs
q2 *= qs
{interpolate}
{call}
"""
"""Perspective-correct weights, the varyings and the fragment program's call
(:data:`PROGRAM_CALL`, or for a user's program :data:`CHECKED_CALL`)."""

PROGRAM_CALL = "src[0], src[1], src[2], src[3] = PROGRAM({program_args})\n"

CHECKED_PROGRAM = '''

@njit(cache={cache}, error_model="numpy")
def checked_program(args):
    """The user's program with its exceptions caught: ok, r, g, b, a."""
    try:
        r, g, b, a = PROGRAM(*args)
        return True, float(r), float(g), float(b), float(a)
    except Exception:
        return False, 0.0, 0.0, 0.0, 0.0
'''
CHECK_PARAMETERS = ", failure, failure_values"
CHECKED_CALL = """\
ok, src[0], src[1], src[2], src[3] = checked_program({argument_tuple})
if not ok and failure[tile, 0] < 0:
    failure[tile, 0], failure[tile, 1], failure[tile, 2] = t, x, y
    {record_values}
"""
SKIP_FAILED = """\
if failure[tile, 0] >= 0:         # the program raised in this tile: the draw is undone
    break
"""
"""A user's program (``FragmentProgram.checked``) is called through ``checked_program``,
which catches what it raises (Numba cannot let an exception leave a parallel loop). The
first failing fragment of a tile records its triangle, pixel and the program's varying
and derivative arguments in ``failure[tile]`` and ``failure_values[tile]``, and the tile
stops; ``rasterize`` then undoes the draw and calls the program again with those
arguments, from Python, for its own exception and message."""

TRACE_PARAMETERS = ", trace_slot, trace_count, trace_log"
TRACE_BEFORE = """\
slot = trace_slot[y, x]
rec = 0
if slot >= 0:
    rec = trace_count[slot]
    trace_count[slot] = rec + 1
    if rec < trace_log.shape[1]:
        trace_log[slot, rec, {triangle}] = t
        trace_log[slot, rec, {depth}] = zs
        if DEPTH_TEST:
            trace_log[slot, rec, {depth_before}] = depth[y, x]
        for c in range(4):
            trace_log[slot, rec, {color_before} + c] = color[y, x, c]
    else:                         # never: the caller sized the log
        slot = -1
"""
TRACE_PROGRAM = """\
if slot >= 0:
    for c in range(4):
        trace_log[slot, rec, {program_color} + c] = src[c]
"""
TRACE_AFTER = """\
if slot >= 0:
    if not (passed and COLOR_WRITE):      # shaded for the history only
        {shade}
        for c in range(4):
            trace_log[slot, rec, {program_color} + c] = src[c]
    stencil_passed = True
    if STENCIL_TEST:
        stencil_passed = compare(stencil_func, stencil_ref & stencil_value_mask,
                                 s & stencil_value_mask)
        trace_log[slot, rec, {stencil_before}] = s
        trace_log[slot, rec, {stencil_after}] = stencil[y, x]
        trace_log[slot, rec, {stencil_passed}] = stencil_passed
    if DEPTH_TEST:
        trace_log[slot, rec, {depth_after}] = depth[y, x]
        if stencil_passed:
            trace_log[slot, rec, {depth_passed}] = passed
    for c in range(4):
        trace_log[slot, rec, {color_after} + c] = color[y, x, c]
"""
"""The traced loop's additions: its parameters, code before the tests, after the
program's call (appended to :data:`SHADE`) and after the write; the field indices come
from :data:`TRACE_LAYOUT`. An untraced loop has none of them. ``trace_slot[y, x]`` is
the row of ``trace_log`` of a traced pixel, -1 elsewhere; each fragment there appends
one record at ``trace_count[slot]``. A pixel lies in one tile, so one thread writes its
row. Fields a draw does not produce (depth without the depth test, ...) keep the NaN the
caller filled in."""


def fill(template: str, **pieces: str) -> str:
    """``template`` with each line that is only ``{name}`` replaced by ``pieces[name]``,
    every line of the piece indented to that placeholder's column; an empty piece drops
    the line. How the generator nests code without counting spaces."""
    lines = []
    for line in template.splitlines(keepends=True):
        stripped = line.strip()
        name = stripped[1:-1]
        if stripped.startswith("{") and stripped.endswith("}") and name in pieces:
            piece = pieces[name]
            if piece:
                margin = line[:len(line) - len(line.lstrip())]
                lines.append(textwrap.indent(piece.rstrip("\n") + "\n", margin))
        else:
            lines.append(line)
    return "".join(lines)


LOADED_LIMIT = 64
"""How many compiled loops a process keeps (least recently used dropped first): each
holds a few MB of machine code, and a notebook making new programs would otherwise keep
every one."""

_LOADED: OrderedDict[tuple, object] = OrderedDict()


def fragment_loop(program: FragmentProgram, features: LoopFeatures, trace: bool = False):
    """The compiled loop for ``program`` with these features on (memoized per process,
    keyed on the program's dependency hash: a new program object with the same code
    reuses it, a changed global or helper compiles anew).

    With ``trace`` it takes three more arguments, ``trace_slot, trace_count, trace_log``,
    and records the fragments of the traced pixels (``TRACE_AFTER``)."""
    dependencies = program.dependency_hash()
    key = (program.module, program.name, dependencies, program.checked, features, trace)
    loop = _LOADED.get(key)
    if loop is None:
        loop = _build(program, features, trace, dependencies)
        _LOADED[key] = loop
        if len(_LOADED) > LOADED_LIMIT:
            _LOADED.popitem(last=False)
    else:
        _LOADED.move_to_end(key)
    return loop


BIN_LIMIT = 1 << 24
"""Most (triangle, tile) entries binned at once, 128 MB: a draw whose triangles cover
more tiles than that is rasterized in batches of consecutive triangles, in order."""

WORK_LIMIT = 1 << 22
"""Most covered pixel-samples (estimated by the triangles' boxes) one call of the loop
gets: the tiles of a batch are split into calls of about this much work, a few tens of
ms, so that Ctrl-C (raised by Python between two calls) stops a long draw within a
second and a user program's failure is noticed soon."""


def rasterize(framebuffer: Framebuffer, setup: SetupTriangles, ops: FragmentOps,
              program: FragmentProgram, uniforms: tuple, textures: tuple,
              trace: tuple = (), multisample: bool = True) -> None:
    """Run the fragment loop over the set-up triangles into ``framebuffer``: bin them into
    :data:`TILE_SIZE` tiles (in batches of at most :data:`BIN_LIMIT` entries), pack the
    fragment state, call the loop on groups of tiles (:data:`WORK_LIMIT`). ``trace``,
    the arrays of :meth:`softpipe.pipeline.trace.PixelTrace.loop_arrays`, selects its
    traced variant (one sample per pixel only); ``multisample`` is GL_MULTISAMPLE,
    which a framebuffer of one sample ignores. Only the buffers the enabled tests use
    are allocated. A user's program that raises leaves the framebuffer as it was and
    raises :class:`~softpipe.errors.FragmentProgramError`."""
    fb = framebuffer
    depth = fb.ensure_depth() if ops.depth_test else _NO_DEPTH[fb.samples > 1]
    stencil = fb.ensure_stencil() if ops.stencil_test else _NO_STENCIL[fb.samples > 1]
    features = loop_features(ops, fb.hdr, fb.samples, multisample)
    loop = fragment_loop(program, features, trace=bool(trace))
    tiles_x = -(-fb.width // TILE_SIZE)
    tiles_y = -(-fb.height // TILE_SIZE)
    arguments = (setup.corners, setup.edges, setup.bias, setup.bbox, setup.plane,
                 setup.depth_offset, setup.depth, setup.inv_w, setup.varyings, fb.color,
                 depth, stencil, pack_ops(ops), np.array(ops.blend_color, dtype=np.float64),
                 uniforms, textures, *trace)
    check: tuple[np.ndarray, ...] = ()
    if program.checked:
        written = [(fb.color, features.color_write), (depth, features.depth_write),
                   (stencil, features.stencil_test)]
        saved = _saved_region(setup.bbox, [buffer for buffer, used in written if used])
        check = (np.full((tiles_x * tiles_y, 3), -1, dtype=np.int64),
                 np.zeros((tiles_x * tiles_y, max(1, sum(_recorded_sizes(program))))))
    first = 0
    while first < len(setup.bbox):
        tile_start, tile_tris, tile_work, first = bin_triangles(
            setup.bbox, first, BIN_LIMIT, TILE_SIZE, tiles_x, tiles_y)
        for tiles in tile_groups(tile_work, WORK_LIMIT * fb.samples):
            try:
                loop(tiles_x, TILE_SIZE, tiles, tile_start, tile_tris, *arguments, *check)
            except TypingError as error:
                raise _compile_failure(program, error) from None
            if check and (check[0][:, 0] >= 0).any():
                for buffer, region, values in saved:
                    buffer[region] = values
                raise _program_failure(program, check, uniforms, textures)


def tile_groups(tile_work: np.ndarray, limit: int) -> list[np.ndarray]:
    """The tiles that hold work, in groups of about ``limit`` work each (a tile's own work
    may exceed it), each group's even-numbered tiles first, then its odd ones, so that
    each thread's contiguous share of the parallel loop mixes busy and idle regions."""
    busy = np.flatnonzero(tile_work)
    bounds = np.searchsorted(np.cumsum(tile_work[busy]), np.arange(limit, tile_work.sum(),
                                                                    limit), side="right")
    return [np.concatenate((group[0::2], group[1::2]))
            for group in np.split(busy, bounds) if len(group)]


def _saved_region(bbox: np.ndarray, buffers: list[np.ndarray]) -> list[tuple]:
    """(buffer, region, copy) of the pixels that a draw's triangle boxes ``bbox`` cover,
    for each buffer the draw can write, so that a failed draw can be undone (the price
    of undoing: a copy of that region while a user's program draws)."""
    region = (slice(bbox[:, 1].min(), bbox[:, 3].max() + 1),
              slice(bbox[:, 0].min(), bbox[:, 2].max() + 1))
    return [(buffer, region, buffer[region].copy()) for buffer in buffers]


def _compile_failure(program: FragmentProgram, error: TypingError) -> FragmentProgramError:
    """The error for a program Numba cannot compile with a draw's arguments: what Numba
    found and where in the program, under the program's name, in a few lines instead of
    Numba's forty."""
    message = str(error)
    lines = [line.strip() for line in message.splitlines() if line.strip()]
    found = re.search(r"wrong tuple length .*expected 4, got (\d+)", message)
    specific = re.search(r"NumbaTypeError: (.*)", message)
    if found:
        problem = f"it returns {found.group(1)} values, not four numbers (r, g, b, a)"
    elif specific:
        problem = specific.group(1)
    else:
        problem = next((line for line in lines if not line.startswith(
            ("Failed in", "During:", "File ", "<source", "^", "-"))), "a typing error")
    code = program.function.__code__
    where = next((line for line in lines if line.startswith("File ")
                  and "softpipe_loop_" not in line),
                 f'File "{code.co_filename}", line {code.co_firstlineno}')
    return FragmentProgramError(
        f"fragment program {program.name} does not compile with this draw's arguments: "
        f"{problem} ({where.rstrip(':')}). A fragment program returns four numbers "
        f"(r, g, b, a) and only reads its arguments: uniform arrays and textures are "
        f"read-only")


def _recorded_sizes(program: FragmentProgram) -> list[int]:
    """The lengths of the tuples a failing fragment records in ``failure_values``, in
    order: each varying, then each derivative's dx and dy (:data:`CHECKED_CALL`)."""
    return [*program.varyings.values(),
            *(program.varyings[name] for name in program.derivatives for _ in "xy")]


def _program_failure(program: FragmentProgram, check: tuple, uniforms: tuple,
                     textures: tuple) -> FragmentProgramError:
    """The error for the first tile whose fragment failed: the program called again,
    from Python, with that fragment's arguments, for its own exception."""
    failure, values = check
    tile = int(np.flatnonzero(failure[:, 0] >= 0)[0])
    _, x, y = (int(v) for v in failure[tile])
    offsets = np.cumsum([0, *_recorded_sizes(program)])
    arguments = [tuple(float(v) for v in values[tile, a:b])
                 for a, b in zip(offsets[:-1], offsets[1:], strict=True)]
    cause: BaseException | None = None
    try:
        program.kernel(*arguments, *uniforms, *textures)
    except Exception as error:                       # the program's own exception
        cause = error
    what = f"{type(cause).__name__}: {cause}" if cause is not None else "an exception"
    failure_error = FragmentProgramError(
        f"fragment program {program.name} raised {what} at pixel ({x}, {y}); the draw "
        f"was undone")
    failure_error.__cause__ = cause
    return failure_error


_NO_DEPTH = (np.ones((1, 1), dtype=np.float32), np.ones((1, 1, 1), dtype=np.float32))
_NO_STENCIL = (np.zeros((1, 1), dtype=np.uint8), np.zeros((1, 1, 1), dtype=np.uint8))
"""Stand-ins the loop receives for buffers that do not exist, with one sample per pixel
and with several; it never touches them."""


def loop_source(program: FragmentProgram, features: LoopFeatures, trace: bool,
                importable: bool = True) -> str:
    """The loop's source: each varying component's corner values read into scalars once
    per triangle (a store to the colour buffer could alias the array, so the compiler
    would reload them per fragment), interpolated per fragment, and passed to the
    program as a tuple per varying (tuples cost no reference counting, where a slice of
    an array would, per fragment).

    Derivatives, for the varyings the program asks them of, are coarse 2x2-quad
    differences as GPUs (llvmpipe too) compute dFdx and dFdy: in the quad of pixels
    (2i..2i+1, 2j..2j+1), dFdx = v(right) - v(base) and dFdy = v(above) - v(base) with
    base the centre (2i + 0.5, 2j + 0.5). The three values come exactly from the
    triangle's plane equations, also where those centres lie outside the triangle (a GPU
    runs helper invocations there); a point beyond the plane's horizon (sum q_k <= 0)
    counts as 0.
    """
    args, hoist, lines, offset = [], [], [], 0
    scalars: list[str] = []             # the varying components, in the program's order
    slopes: dict[str, list[list[str]]] = {}          # per varying: its dx, dy components
    if program.derivatives:
        lines += ["hqx = x - (x & 1) + 0.5 - ox",
                  "hqy = y - (y & 1) + 0.5 - oy",
                  "hp1 = b1x * hqx + b1y * hqy",
                  "hp2 = b2x * hqx + b2y * hqy",
                  "ha0, ha1, ha2 = (1.0 - hp1 - hp2) * iw0, hp1 * iw1, hp2 * iw2",
                  "hr0, hr1, hr2 = ha0 - (b1x + b2x) * iw0, ha1 + b1x * iw1, ha2 + b2x * iw2",
                  "hu0, hu1, hu2 = ha0 - (b1y + b2y) * iw0, ha1 + b1y * iw1, ha2 + b2y * iw2",
                  "hsa, hsr, hsu = ha0 + ha1 + ha2, hr0 + hr1 + hr2, hu0 + hu1 + hu2",
                  "hsa = 1.0 / hsa if hsa > 0.0 else 0.0",
                  "hsr = 1.0 / hsr if hsr > 0.0 else 0.0",
                  "hsu = 1.0 / hsu if hsu > 0.0 else 0.0"]
    for name, size in program.varyings.items():
        names = [f"v{offset + i}" for i in range(size)]
        scalars += names
        for i, v in enumerate(names):
            j = offset + i
            hoist.append(f"{v}_0, {v}_1, {v}_2 = vary[k0, {j}], vary[k1, {j}], vary[k2, {j}]")
            lines.append(f"{v} = q0 * {v}_0 + q1 * {v}_1 + q2 * {v}_2")
            if name in program.derivatives:
                at_point = {point: f"(h{point}0 * {v}_0 + h{point}1 * {v}_1 + h{point}2 * {v}_2)"
                            for point in "aru"}
                lines += [f"{v}_dx = {at_point['r']} * hsr - {at_point['a']} * hsa",
                          f"{v}_dy = {at_point['u']} * hsu - {at_point['a']} * hsa"]
        args.append("(" + ", ".join(names) + ",)")
        if name in program.derivatives:
            slopes[name] = [[f"{v}_{axis}" for v in names] for axis in ("dx", "dy")]
        offset += size
    for name in program.derivatives:
        for slope in slopes[name]:
            args.append("(" + ", ".join(slope) + ",)")
            scalars += slope
    args += [f"uniforms[{i}]" for i in range(len(program.uniforms))]
    # each texture's sampler tuple taken out of ``textures`` before the parallel loop:
    # Numba's prange cannot receive a tuple of (heterogeneous) tuples
    args += [f"texture_{i}" for i in range(len(program.textures))]
    switches = {name.upper(): on for name, on in asdict(features).items()}
    enabled = [name for name, on in asdict(features).items()
               if on is True and name != "multisample"] + ["trace"] * trace
    if features.samples > 1:
        enabled.append(f"{features.samples} samples"
                       + ("" if features.multisample else " at the centre"))
    call = PROGRAM_CALL
    if program.checked:
        call = fill(CHECKED_CALL, record_values=_literal("\n".join(
            f"failure_values[tile, {j}] = {v}" for j, v in enumerate(scalars))))
    shade = fill(SHADE, interpolate=_literal("\n".join(lines)), call=call).format(
        program_args=", ".join(args),
        argument_tuple="(" + "".join(f"{arg}, " for arg in args) + ")")
    traced = {"trace_before": TRACE_BEFORE.format(**_TRACE_FIELD),
              "trace_after": fill(TRACE_AFTER, shade=_literal(shade)).format(**_TRACE_FIELD),
              "shade": shade + TRACE_PROGRAM.format(**_TRACE_FIELD)} if trace else {
              "trace_before": "", "trace_after": "", "shade": shade}
    multisampled = features.samples > 1
    at = "y, x, m" if multisampled else "y, x"
    rows = fill(SAMPLE_ROWS if multisampled else PIXEL_ROWS, **traced, clamp=CLAMP,
                row_edges=ROW_EDGES,
                tests=FRAGMENT_TESTS.format(at=at), write=COLOR_WRITE.format(at=at))
    code = {"unpack_textures": "\n".join(f"texture_{i} = borrowed_sampler(textures[{i}])"
                                         for i in range(len(program.textures))),
            "hoist": "\n".join(hoist), "rows": rows,
            "skip_failed": SKIP_FAILED if program.checked else "",
            "sample_positions": _sample_constants(features) if multisampled else "",
            "sample_arrays": SAMPLE_ARRAYS if multisampled else ""}
    source = fill(LOOP_TEMPLATE, **{name: _literal(piece) for name, piece in code.items()})
    for index, name in enumerate(OPS_LAYOUT):
        source = re.sub(rf"\b{name}\b", f"ops[{index}]", source)
    return source.format(
        description=f"{program.module}.{program.name} with {', '.join(enabled) or 'no tests'}",
        program_import=(f"from {program.module} import {program.name} as _program\n"
                        f"PROGRAM = _program.kernel\n") if importable else "",
        features="\n".join(f"{name} = {on}" for name, on in switches.items()),
        color_mask=OPS_LAYOUT.index("color_mask_r"),
        step=SUBPIXEL, half=SUBPIXEL // 2, cache=importable,
        trace_parameters=TRACE_PARAMETERS if trace else "",
        checked_program=CHECKED_PROGRAM.format(cache=importable) if program.checked else "",
        check_parameters=CHECK_PARAMETERS if program.checked else "")


def _sample_constants(features: LoopFeatures) -> str:
    """The multisample loop's sample positions as offsets from the pixel centre: in 1/256
    pixel for the edge tests and in pixels for the depth plane."""
    xs, ys = sample_offsets(features.samples, features.multisample)
    return "\n".join([f"SAMPLE_DX = {tuple(x - SUBPIXEL // 2 for x in xs)}",
                      f"SAMPLE_DY = {tuple(y - SUBPIXEL // 2 for y in ys)}",
                      f"OFFSET_X = {tuple((x - SUBPIXEL // 2) / SUBPIXEL for x in xs)}",
                      f"OFFSET_Y = {tuple((y - SUBPIXEL // 2) / SUBPIXEL for y in ys)}"])


def _literal(code: str) -> str:
    """Code to be placed into a template that ``str.format`` fills afterwards: its braces
    doubled, so they come out as written."""
    return code.replace("{", "{{").replace("}", "}}")


def _build(program: FragmentProgram, features: LoopFeatures, trace: bool, dependencies: str):
    """The loop from the compile cache's file, or, for a program that cannot be imported
    by module and name or where the file cannot be written, compiled in memory."""
    if program.importable:
        loop = _cached_loop(program, features, trace, dependencies)
        if loop is not None:
            return loop
    _LOG.info("softpipe: compiling the fragment loop of %s in memory (once per process; "
              "typically 5-30 s)", program.name)
    source = loop_source(program, features, trace, importable=False)
    namespace = {"PROGRAM": program.kernel, "__name__": "softpipe_generated_loop"}
    exec(compile(source, f"<softpipe loop for {program.name}>", "exec"), namespace)
    return namespace["rasterize"]


def _cached_loop(program: FragmentProgram, features: LoopFeatures, trace: bool,
                 dependencies: str):
    """The loop imported from its file in the compile cache, named by the hash of
    softpipe's sources, the program's dependencies and the loop's source; the file is
    written when missing and written again when it holds anything else (a truncated or
    edited file would otherwise compile). None when it cannot be written."""
    source = loop_source(program, features, trace)
    key = f"{SOURCES_HASH}{dependencies}{source}"
    digest = hashlib.sha1(key.encode()).hexdigest()[:16]
    name = f"softpipe_loop_{program.name}_{digest}"
    folder = writable_cache_dir()
    path = folder / f"{name}.py"
    try:
        held = path.read_text() if path.exists() else None
    except (OSError, UnicodeDecodeError):
        held = ""
    if held != source:       # an existing good file is kept: its mtime keys Numba's cache
        if held is not None:
            warn_cache_file(path, "does not hold the loop it is named for")
        try:
            temporary = path.with_suffix(f".{os.getpid()}.tmp")
            temporary.write_text(source)
            os.replace(temporary, path)
        except OSError as error:
            warn_cache_file(path, f"could not be written ({error.strerror or error})")
            return None
    if name not in compiled_loops():
        _LOG.info("softpipe: compiling the fragment loop of %s (its first use with these "
                  "tests enabled; typically 5-30 s, once: later runs load it from %s)",
                  program.name, folder)
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None     # always, for a .py path
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module.rasterize


@njit(cache=True)
def span(e_start, step, bias, x_start, lo, hi):
    """Narrow [lo, hi] to the x where e_start + step (x - x_start) >= bias (integers).

    The covered pixels of a row of a triangle: one such inequality per edge. Floor
    division is exact on int64, so the span is exactly the set of covered centres.
    """
    if step > 0:
        lo = max(lo, x_start - ((e_start - bias) // step))           # ceil((bias - e) / step)
    elif step < 0:
        hi = min(hi, x_start + (e_start - bias) // (-step))
    elif e_start < bias:
        hi = lo - 1
    return lo, hi


@njit(cache=True)
def bin_triangles(bbox, first, limit, tile_size, tiles_x, tiles_y):
    """Triangles per screen tile, in primitive order, from triangle ``first`` on until
    ``limit`` (triangle, tile) entries would be exceeded (at least one triangle):
    (tile_start, tile_tris, tile_work, next_first) such that tile i's triangles are
    tile_tris[tile_start[i]:tile_start[i + 1]], tile_work[i] is the pixels of their
    boxes inside tile i (an estimate of its fragments) and next_first is the first
    triangle not binned. Counted first, then filled."""
    n_tiles = tiles_x * tiles_y
    last, entries = first, 0
    while last < bbox.shape[0]:
        count = ((bbox[last, 2] // tile_size - bbox[last, 0] // tile_size + 1)
                 * (bbox[last, 3] // tile_size - bbox[last, 1] // tile_size + 1))
        if entries + count > limit and last > first:
            break
        entries += count
        last += 1
    start = np.zeros(n_tiles + 1, dtype=np.int64)
    work = np.zeros(n_tiles, dtype=np.int64)
    for t in range(first, last):
        for ty in range(bbox[t, 1] // tile_size, bbox[t, 3] // tile_size + 1):
            rows = (min(bbox[t, 3], ty * tile_size + tile_size - 1)
                    - max(bbox[t, 1], ty * tile_size) + 1)
            for tx in range(bbox[t, 0] // tile_size, bbox[t, 2] // tile_size + 1):
                columns = (min(bbox[t, 2], tx * tile_size + tile_size - 1)
                           - max(bbox[t, 0], tx * tile_size) + 1)
                start[ty * tiles_x + tx + 1] += 1
                work[ty * tiles_x + tx] += rows * columns
    for i in range(n_tiles):
        start[i + 1] += start[i]
    fill = start[:-1].copy()
    tris = np.empty(start[n_tiles], dtype=np.int64)
    for t in range(first, last):
        for ty in range(bbox[t, 1] // tile_size, bbox[t, 3] // tile_size + 1):
            for tx in range(bbox[t, 0] // tile_size, bbox[t, 2] // tile_size + 1):
                tile = ty * tiles_x + tx
                tris[fill[tile]] = t
                fill[tile] += 1
    return start, tris, work, last
