"""Pixel history, the recording side: every clear and fragment that reached a traced
pixel, in order (RenderDoc's model), for the frames drawn while
:meth:`softpipe.Context.trace_pixels` is on. The pipeline calls a :class:`PixelTrace`
as an observer of each clear and draw; the events it keeps print as a table.

Pixels are named in **GL window coordinates**: ``x`` counts columns from the left,
``y`` rows from the *bottom*, as ``glReadPixels`` and ``gl_FragCoord`` do. The image
of :meth:`~softpipe.Context.read_pixels` is top row first, so pixel (x, y) is
``read_pixels()[height - 1 - y, x]``.

A draw's fragments come from the traced variant of the fragment loop
(:mod:`softpipe.pipeline.raster`, compiled only when tracing); an untraced draw runs a
loop with no trace code. A history is a list of plain dataclasses,
:class:`ClearEvent` and :class:`FragmentEvent`, each pointing at its :class:`Call`; it
prints as a table.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass
from html import escape

import numpy as np

from .. import constants as gl
from ..state import ClearValues
from ..textures.preview import as_rgb8
from ..validation import integer
from .raster import TRACE_LAYOUT

_FIELD = {name: i for i, name in enumerate(TRACE_LAYOUT)}
_COLOR_BEFORE = _FIELD["color_before_r"]
_PROGRAM = _FIELD["program_color_r"]
_COLOR_AFTER = _FIELD["color_after_r"]


@dataclass(frozen=True)
class Call:
    """One traced clear or draw.

    Attributes
    ----------
    index : int
        Its position among the traced calls (clears and draws), from 0.
    name : str
        ``"clear"`` or ``"draw"``, with the draw's label if it was given one.
    state : dict
        The GL state that decides what the call does to a pixel, GL enumerants by name:
        for a draw the stencil, depth and blend state, colour mask, culling, the program
        and triangle count; for a clear its mask, clear values and write masks.
    """

    index: int
    name: str
    state: dict

    def summary(self) -> str:
        """The state in one line, as GL's calls would set it."""
        s = self.state
        if self.name == "clear":
            written = [f"{key} {s[key]}" for key in ("color", "depth", "stencil") if key in s]
            return f"clear({' | '.join(s['mask'])})  " + "  ".join(written)
        mask = "".join(c if on else "-" for c, on in zip("RGBA", s["color_mask"], strict=True))
        parts = [f"{self.name} ({s['program']}, {s['triangles']} triangles)",
                 f"color mask {mask}"]
        if s["stencil_test"]:
            parts.append(f"stencil {s['stencil_func']} ref {s['stencil_ref']} "
                         f"mask {s['stencil_value_mask']:#04x}, op {'/'.join(s['stencil_op'])}, "
                         f"write {s['stencil_write_mask']:#04x}")
        else:
            parts.append("stencil off")
        if s["depth_test"]:
            parts.append(f"depth {s['depth_func']}{'' if s['depth_mask'] else ', no write'}")
        else:
            parts.append("depth off")
        if s["blend"]:
            src_rgb, dst_rgb, src_alpha, dst_alpha = s["blend_func"]
            alpha = "" if (src_rgb, dst_rgb) == (src_alpha, dst_alpha) else \
                f", alpha {src_alpha} {dst_alpha}"
            parts.append(f"blend {src_rgb} {dst_rgb}{alpha}")
        else:
            parts.append("blend off")
        return "  ".join(parts)


@dataclass(frozen=True)
class ClearEvent:
    """A glClear that touched the pixel: the buffer values after it.

    Attributes
    ----------
    call : Call
    color_after : tuple of 4 ints (0..255), or of 4 floats in an HDR buffer
    depth_after : float or None
    stencil_after : int or None
        None for a depth or stencil buffer that does not exist yet.
    """

    call: Call
    color_after: tuple
    depth_after: float | None
    stencil_after: int | None


@dataclass(frozen=True)
class FragmentEvent:
    """One fragment of a draw at the pixel.

    Attributes
    ----------
    call : Call
    triangle : int
        Index into the drawn mesh's triangles, as the caller gave them (also for a
        triangle that clipping cut into several).
    barycentrics : tuple of 3 floats
        (b0, b1, b2), perspective-correct weights of the triangle's corners in the mesh's
        order at the pixel centre: the varyings are sum b_k v_k. Computed exactly from
        the clip coordinates (homogeneous rasterization, Olano & Greer 1997).
    depth : float
        The fragment's window depth, as the depth test compared it.
    program_color : tuple of 4 floats
        What the fragment program returned, unclamped. The loop runs the program only
        for fragments that pass and may write colour; for the others it is run for the
        history alone, to show what the fragment would have written.
    stencil_passed, depth_passed : bool or None
        The tests' outcomes; None where a test is disabled (and the depth test is not
        reached after a stencil failure).
    stencil_before, stencil_after : int or None
    depth_before, depth_after : float or None
    color_before, color_after : tuple of 4
        The buffer values at the pixel around this fragment; depth and stencil are None
        where the draw does not use them. Colours are as stored: 0..255 integers, or
        floats in an HDR buffer.
    """

    call: Call
    triangle: int
    barycentrics: tuple[float, ...]
    depth: float
    program_color: tuple[float, ...]
    stencil_passed: bool | None
    depth_passed: bool | None
    stencil_before: int | None
    stencil_after: int | None
    depth_before: float | None
    depth_after: float | None
    color_before: tuple
    color_after: tuple


class PixelHistory(list):
    """The events at pixel (x, y), oldest first; ``str()`` and ``repr()`` give a table, a
    notebook shows it as an HTML table with colour swatches.

    Parameters
    ----------
    x, y : int
        The pixel, GL window coordinates (y up).
    events : iterable of ClearEvent and FragmentEvent
    """

    def __init__(self, x: int, y: int, events: Iterable = ()):
        super().__init__(events)
        self.x, self.y = x, y

    @property
    def final_color(self) -> tuple | None:
        """The colour the last event left (read_pixels' value there), None if no event."""
        return self[-1].color_after if self else None

    def as_dicts(self) -> list[dict]:
        """The events as nested plain dicts (``dataclasses.asdict``), with a ``kind``."""
        return [{"kind": type(event).__name__, **asdict(event)} for event in self]

    def format(self) -> str:
        """A readable table: one line per call, one indented line per fragment."""
        lines = [f"pixel ({self.x}, {self.y}) in GL window coordinates (y up): "
                 f"{len(self)} events, final colour {_color(self.final_color)}"]
        call = None
        for event in self:
            if event.call is not call:
                call = event.call
                lines.append(f"call {call.index:<3} {call.summary()}")
                if isinstance(event, FragmentEvent):
                    lines.append(_FRAGMENT_HEADER)
            if isinstance(event, ClearEvent):
                lines.append(f"    -> colour {_color(event.color_after)}  depth "
                             f"{_value(event.depth_after)}  stencil {_value(event.stencil_after)}")
            else:
                lines.append(_fragment_row(event))
        return "\n".join(lines)

    __str__ = __repr__ = format

    def _repr_html_(self) -> str:
        """The table of :meth:`format` as HTML, each colour beside a swatch (notebooks)."""
        width = len(_FRAGMENT_COLUMNS)
        rows, call = [], None
        for event in self:
            if event.call is not call:
                call = event.call
                rows.append(f'<tr><th colspan="{width}" style="text-align:left">call '
                            f"{call.index}: {escape(call.summary())}</th></tr>")
                if isinstance(event, FragmentEvent):
                    rows.append("<tr>" + "".join(f"<th>{escape(name)}</th>"
                                                 for name, _ in _FRAGMENT_COLUMNS) + "</tr>")
            if isinstance(event, ClearEvent):
                rows.append(f'<tr><td colspan="{width}">&rarr; colour '
                            f"{_swatch(event.color_after)}{escape(_color(event.color_after))}"
                            f"  depth {_value(event.depth_after)}  stencil "
                            f"{_value(event.stencil_after)}</td></tr>")
            else:
                cells = [escape(cell) for cell in _fragment_cells(event)]
                cells[-2] = _swatch(event.program_color) + cells[-2]
                cells[-1] = _swatch(event.color_after) + cells[-1]
                rows.append("<tr>" + "".join(f"<td>{cell}</td>" for cell in cells) + "</tr>")
        caption = (f"pixel ({self.x}, {self.y}) in GL window coordinates (y up): {len(self)} "
                   f"events, final colour {_swatch(self.final_color)}"
                   f"{escape(_color(self.final_color))}")
        return (f'<table style="font-family:monospace"><caption style="text-align:left">'
                f"{caption}</caption>{''.join(rows)}</table>")


_FRAGMENT_COLUMNS = (("tri", ">5"), ("barycentrics", "<18"), ("depth", "<9"),
                     ("stencil", "<9"), ("s.test", "<6"), ("d.test", "<6"),
                     ("program colour", "<23"), ("colour after", ""))
"""The fragment rows' columns: name and text alignment/width."""

_FRAGMENT_HEADER = "    " + "  ".join(f"{name:{align}}" for name, align in _FRAGMENT_COLUMNS)


def _fragment_cells(event: FragmentEvent) -> list[str]:
    """A fragment's row as text cells, one per column of :data:`_FRAGMENT_COLUMNS`."""
    stencil = (f"{event.stencil_before} -> {event.stencil_after}"
               if event.stencil_before is not None else "-")
    return [str(event.triangle), " ".join(f"{b:.3f}" for b in event.barycentrics),
            f"{event.depth:.6f}", stencil, _test(event.stencil_passed),
            _test(event.depth_passed), " ".join(f"{c:.3f}" for c in event.program_color),
            _color(event.color_after)]


def _fragment_row(event: FragmentEvent) -> str:
    cells = zip(_fragment_cells(event), _FRAGMENT_COLUMNS, strict=True)
    return "    " + "  ".join(f"{cell:{align}}" for cell, (_, align) in cells)


def _test(outcome: bool | None) -> str:
    return "-" if outcome is None else ("pass" if outcome else "FAIL")


def _value(value) -> str:
    return "-" if value is None else f"{value:g}"


def _swatch(color) -> str:
    """A small square of ``color``'s RGB for the HTML table: 0..255 integers (an 8-bit
    buffer) as they are, floats clamped to [0, 1] (NaN black); nothing for None."""
    if color is None:
        return ""
    stored = all(isinstance(c, int) for c in color)
    rgb = as_rgb8(np.array([[color[:3]]], dtype=np.uint8 if stored else np.float64))[0, 0]
    return (f'<span style="display:inline-block;width:0.9em;height:0.9em;'
            f'border:1px solid #888;margin-right:0.3em;vertical-align:middle;'
            f'background:#{rgb[0]:02x}{rgb[1]:02x}{rgb[2]:02x}"></span>')


def _color(color) -> str:
    if color is None:
        return "-"
    return "(" + ", ".join(f"{c:g}" for c in color) + ")"


class PixelTrace:
    """The recording side: which pixels are traced, their events so far, and the
    arrays the traced fragment loop writes into. Made by ``Context.trace_pixels``."""

    def __init__(self, pixels, width: int, height: int, hdr: bool):
        self.pixels = _pixel_list(pixels, width, height)
        self.hdr = hdr
        self.slot = np.full((height, width), -1, dtype=np.int32)
        for i, (x, y) in enumerate(self.pixels):
            self.slot[y, x] = i
        self.events: list[list] = [[] for _ in self.pixels]
        self.calls = 0

    def history(self, x, y) -> PixelHistory:
        x, y = integer("x", x), integer("y", y)
        height, width = self.slot.shape
        if not (0 <= x < width and 0 <= y < height) or self.slot[y, x] < 0:
            raise ValueError(f"x, y: pixel ({x}, {y}) is not traced; traced pixels are "
                             f"{self.pixels}")
        return PixelHistory(x, y, self.events[self.slot[y, x]])

    def begin_clear(self, mask: int, values: ClearValues, ops) -> Call:
        """The next traced call, a glClear(mask) with these clear values and write masks."""
        return self._next_call("clear", _clear_state(mask, values, ops))

    def begin_draw(self, label: str | None, ops, raster, program_name: str,
                   triangles: int) -> Call:
        """The next traced call, a draw of ``triangles`` with this state."""
        name = "draw" if label is None else f"draw {label}"
        return self._next_call(name, _draw_state(ops, raster, program_name, triangles))

    def _next_call(self, name: str, state: dict) -> Call:
        call = Call(self.calls, name, state)
        self.calls += 1
        return call

    def record_clear(self, call: Call, framebuffer, region) -> None:
        """A clear's event at each traced pixel inside ``region`` (rows, cols slices)."""
        rows, cols = region
        for (x, y), events in zip(self.pixels, self.events, strict=True):
            if rows.start <= y < rows.stop and cols.start <= x < cols.stop:
                events.append(ClearEvent(
                    call, self._stored(framebuffer.color[y, x]),
                    None if framebuffer.depth is None else float(framebuffer.depth[y, x]),
                    None if framebuffer.stencil is None else int(framebuffer.stencil[y, x])))

    def loop_arrays(self, bbox: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``trace_slot, trace_count, trace_log`` for a draw of triangles with these pixel
        bounding boxes (T, 4). A triangle covers a pixel at most once and only inside its
        box, so the most boxes over one traced pixel bounds its records: the loop, which
        checks no bounds, cannot write past the log."""
        capacity = 1
        x0, y0, x1, y1 = (np.ascontiguousarray(bbox[:, k]) for k in range(4))
        for x, y in self.pixels:
            inside = (x0 <= x) & (x <= x1) & (y0 <= y) & (y <= y1)
            capacity = max(capacity, int(np.count_nonzero(inside)))
        log = np.full((len(self.pixels), capacity, len(TRACE_LAYOUT)), np.nan)
        return self.slot, np.zeros(len(self.pixels), dtype=np.int64), log

    def record_draw(self, call: Call, count: np.ndarray, log: np.ndarray,
                    source: np.ndarray, clip: np.ndarray, triangles: np.ndarray,
                    viewport: tuple[int, int, int, int]) -> None:
        """Turn the loop's records into events.

        source : (T,) the mesh triangle of each setup triangle; clip : (N, 4) the
        vertex program's clip positions; triangles : (M, 3) the mesh's triangles.
        """
        if count.max(initial=0) > log.shape[1]:
            raise RuntimeError("pixel trace: more fragments than the log was sized for")
        for (x, y), events, n, records in zip(self.pixels, self.events, count, log,
                                              strict=True):
            for record in records[:n]:
                triangle = int(source[int(record[_FIELD["triangle"]])])
                events.append(FragmentEvent(
                    call=call, triangle=triangle,
                    barycentrics=perspective_barycentrics(clip[triangles[triangle]], viewport,
                                                          x, y),
                    depth=float(record[_FIELD["depth"]]),
                    program_color=tuple(float(c) for c in record[_PROGRAM:_PROGRAM + 4]),
                    stencil_passed=_outcome(record[_FIELD["stencil_passed"]]),
                    depth_passed=_outcome(record[_FIELD["depth_passed"]]),
                    stencil_before=_optional(record[_FIELD["stencil_before"]], int),
                    stencil_after=_optional(record[_FIELD["stencil_after"]], int),
                    depth_before=_optional(record[_FIELD["depth_before"]], float),
                    depth_after=_optional(record[_FIELD["depth_after"]], float),
                    color_before=self._stored(record[_COLOR_BEFORE:_COLOR_BEFORE + 4]),
                    color_after=self._stored(record[_COLOR_AFTER:_COLOR_AFTER + 4])))

    def _stored(self, values) -> tuple:
        """Colour channels as stored: ints for an 8-bit buffer, floats for HDR."""
        return tuple(float(v) if self.hdr else int(v) for v in values)


def perspective_barycentrics(corners: np.ndarray, viewport: tuple[int, int, int, int],
                             x: int, y: int) -> tuple[float, ...]:
    """(b0, b1, b2) of pixel (x, y)'s centre for a triangle of clip positions ``corners``
    (3, 4): the weights with sum_k b_k corner_k on the line of sight through the
    centre and sum b_k = 1. With the clip (x, y, w) of the corners as the columns of M,
    b is proportional to M^-1 (x_ndc, y_ndc, 1), and M^-1's rows are proportional to
    the cross products of M's columns; no corner need be in front of the eye."""
    vx, vy, vw, vh = viewport
    px, py = (x + 0.5 - vx) * 2.0 / vw - 1.0, (y + 0.5 - vy) * 2.0 / vh - 1.0
    columns = [(float(c[0]), float(c[1]), float(c[3])) for c in corners]
    weights = []
    for k in range(3):
        (ax, ay, aw), (bx, by, bw) = columns[(k + 1) % 3], columns[(k + 2) % 3]
        weights.append(px * (ay * bw - aw * by) + py * (aw * bx - ax * bw) + (ax * by - ay * bx))
    total = sum(weights)
    return tuple(w / total for w in weights)


def _draw_state(ops, raster, program_name: str, triangles: int) -> dict:
    """The state of a draw that a pixel history shows, GL enumerants by name."""
    name = gl.NAMES.get
    return {
        "program": program_name, "triangles": triangles,
        "cull_face": name(raster.cull_face) if raster.cull_face_enabled else None,
        "color_mask": ops.color_mask,
        "stencil_test": ops.stencil_test, "stencil_func": name(ops.stencil_func),
        "stencil_ref": ops.stencil_ref, "stencil_value_mask": ops.stencil_value_mask,
        "stencil_op": (name(ops.stencil_fail), name(ops.stencil_depth_fail),
                       name(ops.stencil_depth_pass)),
        "stencil_write_mask": ops.stencil_write_mask,
        "depth_test": ops.depth_test, "depth_func": name(ops.depth_func),
        "depth_mask": ops.depth_mask,
        "blend": ops.blend,
        "blend_func": (name(ops.blend_src_rgb), name(ops.blend_dst_rgb),
                       name(ops.blend_src_alpha), name(ops.blend_dst_alpha)),
    }


def _clear_state(mask: int, values: ClearValues, ops) -> dict:
    """The state of a clear that a pixel history shows."""
    state: dict[str, object] = {"mask": buffer_bits(mask)}
    if mask & gl.COLOR_BUFFER_BIT:
        state.update(color=tuple(float(c) for c in values["color"]), color_mask=ops.color_mask)
    if mask & gl.DEPTH_BUFFER_BIT:
        state.update(depth=values["depth"], depth_mask=ops.depth_mask)
    if mask & gl.STENCIL_BUFFER_BIT:
        state.update(stencil=values["stencil"], stencil_write_mask=ops.stencil_write_mask)
    return state


def buffer_bits(mask: int) -> list[str]:
    """glClear's mask as the names of its bits (``constants.NAMES`` cannot tell
    COLOR_BUFFER_BIT from LIGHT0: both are 0x4000)."""
    bits = (("COLOR_BUFFER_BIT", gl.COLOR_BUFFER_BIT), ("DEPTH_BUFFER_BIT", gl.DEPTH_BUFFER_BIT),
            ("STENCIL_BUFFER_BIT", gl.STENCIL_BUFFER_BIT))
    return [name for name, bit in bits if mask & bit]


def _pixel_list(pixels, width: int, height: int) -> list[tuple[int, int]]:
    """Validated (x, y) pairs inside the framebuffer, duplicates dropped, order kept."""
    if isinstance(pixels, (str, bytes)) or not isinstance(pixels, Iterable):
        raise TypeError(f"pixels: expected (x, y) pairs, got {type(pixels).__name__}")
    result: dict[tuple[int, int], None] = {}
    for i, pixel in enumerate(pixels):
        try:
            x, y = pixel
        except (TypeError, ValueError):
            raise TypeError(f"pixels[{i}]: expected an (x, y) pair, got {pixel!r}") from None
        x, y = integer(f"pixels[{i}] x", x), integer(f"pixels[{i}] y", y)
        if not (0 <= x < width and 0 <= y < height):
            raise ValueError(f"pixels[{i}]: ({x}, {y}) lies outside the {width}x{height} "
                             "framebuffer (GL window coordinates: 0 <= x < width, "
                             "0 <= y < height, y up)")
        result[(x, y)] = None
    return list(result)


def _optional(value: float, kind):
    return None if np.isnan(value) else kind(value)


def _outcome(value: float) -> bool | None:
    return None if np.isnan(value) else bool(value)
