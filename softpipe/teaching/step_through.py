"""Step-through: run any sequence of Context calls (a lecture listing, a replay of
:mod:`softpipe.lecture`) through a :class:`Recorder` and keep, after each call or after chosen
ones, the colour, depth and stencil buffers with the call's name and arguments.

    rec = Recorder(sp.Context(320, 240))
    mirror.set_up_view(rec)            # anything that takes a Context takes a Recorder
    mirror.mirror(rec)
    for step in rec.steps:
        print(step)                    # "12 stencil_func(EQUAL, 1, 4294967295)"

The Recorder stands in for the Context: every method call goes through to it, and
everything else (``width``, ``framebuffer``) is the Context's own. Nothing is recorded
and nothing copied unless a Recorder is used; a plain Context has no hook. Snapshots are
read-only arrays, top row first like ``read_pixels``; a call that only sets state (not in
``Context.BUFFER_WRITES``) shares the previous call's arrays instead of copying them.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Collection
from dataclasses import dataclass, field

import numpy as np

from .. import constants as gl
from ..context import Context
from ..pipeline.trace import buffer_bits


@dataclass(frozen=True)
class Step:
    """One recorded call: its position in the sequence, name, arguments, and the buffers
    after it.

    Attributes
    ----------
    index : int
        The call's position among the recorded calls, from 0.
    name : str
        The Context method called.
    args : tuple
    kwargs : dict
        The call's arguments, kept by reference.
    color : (H, W, 4) uint8 or None
    depth : (H, W) float32 or None
    stencil : (H, W) uint8 or None
        The buffers after the call, top row first, as ``read_pixels``, ``read_depth``
        and ``read_stencil`` return them (read-only); None where this call was not
        chosen for a snapshot.
    """

    index: int
    name: str
    args: tuple
    kwargs: dict = field(default_factory=dict)
    color: np.ndarray | None = field(default=None, repr=False)
    depth: np.ndarray | None = field(default=None, repr=False)
    stencil: np.ndarray | None = field(default=None, repr=False)

    @property
    def call(self) -> str:
        """The call as source text, with GL enumerants by name."""
        args = [_argument(self.name, i, a) for i, a in enumerate(self.args)]
        args += [f"{key}={_argument(self.name, key, value)}" for key, value in self.kwargs.items()]
        return f"{self.name}({', '.join(args)})"

    def __str__(self) -> str:
        return f"{self.index} {self.call}"


class Recorder:
    """A Context that records its calls.

    Parameters
    ----------
    ctx : Context
        The Context every call goes to.
    snapshot : bool, collection of str, or callable(Step) -> bool
        Which calls keep their buffers: True (every call), False (none), a collection of
        method names (``{"clear", "draw"}``), or a function of the Step (without
        buffers). ``steps`` lists every call either way.
    """

    def __init__(self, ctx, snapshot: bool | Collection[str] | Callable[[Step], bool] = True):
        if not (isinstance(snapshot, bool) or callable(snapshot)
                or (isinstance(snapshot, Collection) and not isinstance(snapshot, str))):
            raise TypeError("snapshot: expected True/False, a collection of method names or a "
                            f"function of a Step, got {type(snapshot).__name__}")
        self.context = ctx
        self.steps: list[Step] = []
        self._snapshot = snapshot
        self._last: tuple | None = None

    def __getattr__(self, name: str):
        value = getattr(self.context, name)
        if name.startswith("_") or not callable(value):
            return value

        def recorded(*args, **kwargs):
            result = value(*args, **kwargs)
            self._record(name, args, kwargs)
            return result
        recorded.__name__ = recorded.__qualname__ = name
        recorded.__doc__ = value.__doc__
        return recorded

    def _record(self, name: str, args: tuple, kwargs: dict) -> None:
        step = Step(len(self.steps), name, args, dict(kwargs))
        if self._wants(step):
            if self._last is None or name in self.context.BUFFER_WRITES:
                self._last = self._buffers()
            color, depth, stencil = self._last
            step = Step(step.index, name, args, step.kwargs, color, depth, stencil)
        self.steps.append(step)

    def _wants(self, step: Step) -> bool:
        if isinstance(self._snapshot, bool):
            return self._snapshot
        if callable(self._snapshot):
            return bool(self._snapshot(step))
        return step.name in self._snapshot

    def _buffers(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        ctx = self.context
        buffers = (ctx.read_pixels(), ctx.read_depth(), ctx.read_stencil())
        for array in buffers:
            array.flags.writeable = False       # shared by the steps until the next write
        return buffers

    def replay(self, ctx, stop: int | None = None) -> None:
        """Make the recorded calls ``steps[:stop]`` again, on another Context."""
        for step in self.steps[:stop]:
            getattr(ctx, step.name)(*step.args, **step.kwargs)


_ENUM_PARAMETERS = {"cap", "func", "sfail", "dpfail", "dppass", "sfactor", "dfactor",
                    "src_rgb", "dst_rgb", "src_alpha", "dst_alpha", "mode", "light", "pname",
                    "face"}
"""Context parameters that take a GL enumerant (the others are numbers)."""


def _argument(method: str, position: int | str, value) -> str:
    """One argument as the call would be written: an enumerant by name, clear's mask as
    its bits, an array or mesh by its type."""
    parameter = position
    if isinstance(position, int):
        names = list(inspect.signature(getattr(Context, method)).parameters)[1:]
        parameter = names[position] if position < len(names) else ""
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        if method == "clear" and parameter == "mask" and value:
            return " | ".join(buffer_bits(int(value)))        # clear() refuses any other bits
        if parameter in _ENUM_PARAMETERS and int(value) in gl.NAMES:
            return gl.NAMES[int(value)]
        return repr(int(value))
    if isinstance(value, (bool, np.bool_, float, np.floating, str, type(None))):
        return repr(value.item() if isinstance(value, np.generic) else value)
    if isinstance(value, tuple) and len(value) <= 4:
        inner = [_argument(method, "", v) for v in value]
        return "(" + ", ".join(inner) + ("," if len(value) == 1 else "") + ")"
    return f"<{type(value).__name__}>"
