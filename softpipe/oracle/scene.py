"""A golden scene as data: what to draw, in what order, with which meshes, textures and
programs, so that something that is not softpipe can draw it again (docs/oracle.md).

A scene is a list of **calls**, each ``(name, *arguments)`` with ``name`` a
:class:`softpipe.Context` method, in the order GL would receive them. A string argument
is a GL enumerant by its name without ``GL_`` (``"DEPTH_TEST"``; ``"COLOR_BUFFER_BIT|
DEPTH_BUFFER_BIT"`` for a mask): softpipe's constants carry the GL headers' values, so
``DEPTH_TEST`` is 0x0B71 everywhere. Numbers and nested lists (vectors, row-major math
matrices) are passed as they are. The one call with a mapping is ``draw``::

    ("draw", {"mesh": "sphere", "program": "reflect", "uniforms": {"reflectivity": 0.7},
              "textures": {"environmentMap": "sky"}, "label": "drawSphere"})

naming a mesh, a program (or None for the fixed-function pipeline) and textures of the
scene. Programs are named by factory and keyword arguments
(:class:`ProgramSpec`), so the bundle carries the recipe and the GLSL text, not code.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import softpipe as sp
from softpipe import programs as program_factories
from softpipe.mesh import Mesh
from softpipe.programs import Program
from softpipe.textures import CubeMap, Texture2D

NAME = re.compile(r"[a-z0-9][a-z0-9_\-]*")
"""Scene, mesh, texture and program names: lower case, digits, ``_`` and ``-`` (they
become file names)."""

CALLS = frozenset({
    "clear_color", "clear_depth", "clear_stencil", "clear", "enable", "disable",
    "depth_func", "depth_mask", "depth_range", "color_mask", "stencil_func", "stencil_op",
    "stencil_mask", "blend_func", "blend_func_separate", "blend_color", "scissor",
    "viewport", "cull_face", "front_face", "polygon_offset", "color", "light",
    "light_model", "material", "matrix_mode", "load_identity", "push_matrix",
    "pop_matrix", "load_matrix", "mult_matrix", "translate", "rotate", "scale", "frustum",
    "ortho", "perspective", "look_at", "draw"})
"""The Context methods a scene may call: the GL state and the draw, nothing that reads."""

FACTORIES = ("reflection_program", "refraction_program", "dispersion_program",
             "bump_program", "DECAL")
"""The :mod:`softpipe.programs` names a :class:`ProgramSpec` may use."""


@dataclass(frozen=True)
class ProgramSpec:
    """A program by recipe: ``softpipe.programs.<factory>(**kwargs)`` (``DECAL`` is a
    program, not a factory, and takes no arguments)."""

    factory: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if self.factory not in FACTORIES:
            raise ValueError(f"factory: expected one of {', '.join(FACTORIES)}, "
                             f"got {self.factory!r}")
        if self.factory == "DECAL" and self.kwargs:
            raise ValueError("kwargs: DECAL is a program and takes no arguments")

    def build(self) -> Program:
        made = getattr(program_factories, self.factory)
        return made if self.factory == "DECAL" else made(**self.kwargs)


@dataclass(frozen=True)
class Scene:
    """One golden scene (module docstring).

    Parameters
    ----------
    name : str
        Unique in the suite; the bundle's folder name.
    description : str
        What it probes, in a sentence.
    probes : tuple of str
        The GL rules and techniques it probes (``"fill-rule"``, ``"cube-face"``, ...).
    width, height : int
    calls : sequence of tuples
        ``(Context method, *arguments)``, in order.
    meshes, textures, programs : mappings of names
        What the draws name.
    samples : int
        Samples per pixel of the framebuffer.
    """

    name: str
    description: str
    probes: tuple[str, ...]
    width: int
    height: int
    calls: Sequence[tuple]
    meshes: Mapping[str, Mesh] = field(default_factory=dict)
    textures: Mapping[str, Texture2D | CubeMap] = field(default_factory=dict)
    programs: Mapping[str, ProgramSpec] = field(default_factory=dict)
    samples: int = 1

    def __post_init__(self):
        if not isinstance(self.name, str) or not NAME.fullmatch(self.name):
            raise ValueError(f"name: expected lower case letters, digits, '_' and '-', "
                             f"got {self.name!r}")
        for kind in ("meshes", "textures", "programs"):
            for key in getattr(self, kind):
                if not NAME.fullmatch(key):
                    raise ValueError(f"{self.name}: {kind}[{key!r}]: not a valid name")
        object.__setattr__(self, "calls", tuple(tuple(call) for call in self.calls))
        for index, call in enumerate(self.calls):
            self._check_call(index, call)

    def _check_call(self, index: int, call: tuple) -> None:
        where = f"{self.name}: calls[{index}]"
        if not call or call[0] not in CALLS:
            raise ValueError(f"{where}: {call[:1]!r} is not a Context call a scene may make")
        for argument in call[1:]:
            if isinstance(argument, str):
                enumerant(where, argument)
        if call[0] != "draw":
            return
        if len(call) != 2 or not isinstance(call[1], Mapping):
            raise ValueError(f"{where}: draw takes one mapping (mesh, program, ...)")
        draw = call[1]
        if draw.get("mesh") not in self.meshes:
            raise ValueError(f"{where}: draw names mesh {draw.get('mesh')!r}, not in meshes")
        if draw.get("program") is not None and draw["program"] not in self.programs:
            raise ValueError(f"{where}: draw names program {draw['program']!r}, not in "
                             f"programs")
        for texture in draw.get("textures", {}).values():
            if texture not in self.textures:
                raise ValueError(f"{where}: draw names texture {texture!r}, not in textures")

    @property
    def draws(self) -> list[Mapping[str, Any]]:
        """The draw calls' mappings, in order."""
        return [call[1] for call in self.calls if call[0] == "draw"]

    def program_names(self) -> list[str]:
        """The programs the draws use, in first-use order."""
        names: list[str] = []
        for draw in self.draws:
            if draw.get("program") is not None and draw["program"] not in names:
                names.append(draw["program"])
        return names


def enumerant(where: str, text: str) -> int:
    """The GL value of ``"NAME"`` or ``"NAME|NAME"`` (names of :mod:`softpipe.constants`)."""
    value = 0
    for part in text.split("|"):
        constant = getattr(sp.constants, part.strip(), None)
        if not isinstance(constant, int) or not part.strip().isupper():
            raise ValueError(f"{where}: {part.strip()!r} is not a GL enumerant softpipe knows")
        value |= constant
    return value


def plain(value: Any) -> Any:
    """``value`` with NumPy arrays and scalars as (nested) lists of Python numbers, so JSON
    holds it exactly (a float64 prints with its shortest round-trip repr)."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, Mapping):
        return {key: plain(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(item) for item in value]
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"a scene holds finite numbers only, got {value}")
    return value


def call_arguments(where: str, arguments: Sequence) -> list:
    """A call's arguments as a Context method takes them: enumerant names to values."""
    return [enumerant(where, a) if isinstance(a, str) else a for a in arguments]
