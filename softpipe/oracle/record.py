"""A listing recorded as a scene: a stand-in for :class:`softpipe.Context` that keeps
every state call and draw as data (docs/oracle.md), so the lecture's listings
(:mod:`softpipe.lecture`) become golden scenes without being copied out by hand.

:class:`Recorder` has the Context's ``width`` and ``height`` and every call a scene may
make (:data:`~softpipe.oracle.scene.CALLS`); a state call is kept as
``(method, *arguments)`` with its enumerant arguments turned into names by
:data:`ENUM_ARGUMENTS` and the rest as plain numbers and lists. ``color_ub`` (glColor3ub)
is kept as the ``color`` it sets, each byte divided by 255 exactly as the Context
divides it. ``draw`` names the meshes, textures and programs it sees. Anything else (a
read-back, ``get_matrix``, ``finish``) raises AttributeError: a listing that reads the
framebuffer cannot be replayed from data.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

import softpipe as sp
from softpipe.mesh import Mesh, as_mesh
from softpipe.textures import CubeMap, Texture2D

from .scene import CALLS, ProgramSpec, Scene, plain

_CAPS = ("DEPTH_TEST", "STENCIL_TEST", "BLEND", "CULL_FACE", "LIGHTING", "COLOR_MATERIAL",
         "NORMALIZE", "SCISSOR_TEST", "POLYGON_OFFSET_FILL", "MULTISAMPLE",
         *(f"LIGHT{k}" for k in range(sp.constants.MAX_LIGHTS)))
_FUNCS = ("NEVER", "LESS", "EQUAL", "LEQUAL", "GREATER", "NOTEQUAL", "GEQUAL", "ALWAYS")
_OPS = ("KEEP", "ZERO", "REPLACE", "INCR", "INCR_WRAP", "DECR", "DECR_WRAP", "INVERT")
_FACTORS = ("ZERO", "ONE", "SRC_COLOR", "ONE_MINUS_SRC_COLOR", "SRC_ALPHA",
            "ONE_MINUS_SRC_ALPHA", "DST_ALPHA", "ONE_MINUS_DST_ALPHA", "DST_COLOR",
            "ONE_MINUS_DST_COLOR", "SRC_ALPHA_SATURATE", "CONSTANT_COLOR",
            "ONE_MINUS_CONSTANT_COLOR", "CONSTANT_ALPHA", "ONE_MINUS_CONSTANT_ALPHA")
_FACES = ("FRONT", "BACK", "FRONT_AND_BACK")
_LIGHT_PARAMETERS = ("AMBIENT", "DIFFUSE", "SPECULAR", "POSITION", "SPOT_DIRECTION",
                     "SPOT_EXPONENT", "SPOT_CUTOFF", "CONSTANT_ATTENUATION",
                     "LINEAR_ATTENUATION", "QUADRATIC_ATTENUATION")
_MATERIAL_PARAMETERS = ("AMBIENT", "DIFFUSE", "SPECULAR", "EMISSION", "SHININESS",
                        "AMBIENT_AND_DIFFUSE")

ENUM_ARGUMENTS: dict[str, dict[int, tuple[str, ...]]] = {
    "enable": {0: _CAPS}, "disable": {0: _CAPS},
    "depth_func": {0: _FUNCS}, "stencil_func": {0: _FUNCS},
    "stencil_op": {0: _OPS, 1: _OPS, 2: _OPS},
    "blend_func": {0: _FACTORS, 1: _FACTORS},
    "blend_func_separate": {k: _FACTORS for k in range(4)},
    "cull_face": {0: _FACES}, "front_face": {0: ("CW", "CCW")},
    "light": {0: _CAPS[-sp.constants.MAX_LIGHTS:], 1: _LIGHT_PARAMETERS},
    "light_model": {0: ("LIGHT_MODEL_AMBIENT",)},
    "material": {0: _FACES, 1: _MATERIAL_PARAMETERS},
    "matrix_mode": {0: ("MODELVIEW", "PROJECTION")},
}
"""Which argument positions of which calls are GL enumerants, and the names each may
take (per position: LIGHT0 and COLOR_BUFFER_BIT share a value, so a value alone does not
name itself)."""

MASK_ARGUMENTS: dict[str, dict[int, tuple[str, ...]]] = {
    "clear": {0: ("COLOR_BUFFER_BIT", "DEPTH_BUFFER_BIT", "STENCIL_BUFFER_BIT")}}
"""Arguments that are bit masks of enumerants, written ``"A|B"``."""


def _named(method: str, position: int, value: Any) -> Any:
    if position in ENUM_ARGUMENTS.get(method, {}):
        for name in ENUM_ARGUMENTS[method][position]:
            if getattr(sp.constants, name) == value:
                return name
        raise ValueError(f"{method}: argument {position}: {value!r} is not one of "
                         f"{', '.join(ENUM_ARGUMENTS[method][position])}")
    if position in MASK_ARGUMENTS.get(method, {}):
        bits = MASK_ARGUMENTS[method][position]
        names = [name for name in bits if value & getattr(sp.constants, name)]
        if sum(getattr(sp.constants, name) for name in names) != value or not names:
            raise ValueError(f"{method}: argument {position}: {value!r} is not a mask of "
                             f"{', '.join(bits)}")
        return "|".join(names)
    return plain(value)


class Recorder:
    """A stand-in Context of ``width`` x ``height`` that records (module docstring).

    Parameters
    ----------
    width, height : int
        What the listing reads as ``ctx.width`` and ``ctx.height``.
    names : sequence of (object, str)
        Names for the meshes, textures and program objects the listing draws with
        (matched by identity, a mesh also by equal arrays); an unnamed mesh or texture
        is named ``mesh-<k>`` / ``texture-<k>`` in order of first use, and a mesh equal
        to one seen before (the same arrays) takes that one's name. A program must be
        named, with its recipe in ``programs``.
    programs : mapping of str to ProgramSpec
    """

    def __init__(self, width: int, height: int, names: Sequence[tuple[object, str]] = (),
                 programs: Mapping[str, ProgramSpec] | None = None):
        self.width, self.height = width, height
        self.calls: list[tuple] = []
        self.meshes: dict[str, Mesh] = {}
        self.textures: dict[str, Texture2D | CubeMap] = {}
        self.programs: dict[str, ProgramSpec] = dict(programs or {})
        self._names = list(names)

    def __getattr__(self, method: str) -> Callable[..., None]:
        if method not in CALLS or method == "draw":
            raise AttributeError(f"a recorded listing may make only the state calls and "
                                 f"draws of a scene; it called {method!r}")

        def record(*arguments: Any) -> None:
            self.calls.append((method, *(_named(method, k, a) for k, a in enumerate(arguments))))
        return record

    def color_ub(self, red: int, green: int, blue: int, alpha: int = 255) -> None:
        """glColor3ub as the ``color`` it sets: each byte / 255, as Context.color_ub."""
        self.calls.append(("color", *(float(v) / 255.0 for v in (red, green, blue, alpha))))

    def draw(self, mesh, program=None, uniforms: Mapping[str, object] | None = None,
             textures: Mapping[str, object] | None = None, label: str | None = None) -> None:
        entry: dict[str, Any] = {"mesh": self._mesh_name(mesh), "program": None}
        if program is not None:
            name = self._given_name(program)
            if name is None or name not in self.programs:
                raise TypeError("draw: a recorded program must be named, with its "
                                "ProgramSpec in programs")
            entry["program"] = name
        if uniforms:
            entry["uniforms"] = plain(dict(uniforms))
        if textures:
            entry["textures"] = {key: self._texture_name(value)
                                 for key, value in textures.items()}
        if label is not None:
            entry["label"] = label
        self.calls.append(("draw", entry))

    def _given_name(self, thing: object) -> str | None:
        return next((name for known, name in self._names if known is thing), None)

    def _mesh_name(self, mesh) -> str:
        name = self._given_name(mesh)
        mesh = as_mesh(mesh)
        if name is None:
            name = next((given for known, given in self._names
                         if isinstance(known, Mesh) and _same_mesh(known, mesh)), None)
        if name is None:
            name = next((key for key, seen in self.meshes.items() if _same_mesh(seen, mesh)),
                        f"mesh-{len(self.meshes)}")
        self.meshes.setdefault(name, mesh)
        return name

    def _texture_name(self, texture) -> str:
        name = self._given_name(texture)
        if name is None:
            name = next((key for key, seen in self.textures.items() if seen is texture),
                        f"texture-{len(self.textures)}")
        self.textures.setdefault(name, texture)
        return name


def _same_mesh(a: Mesh, b: Mesh) -> bool:
    def equal(x, y):
        return (x is None) == (y is None) and (x is None or (x.shape == y.shape
                                                            and np.array_equal(x, y)))
    return all(equal(getattr(a, key), getattr(b, key))
               for key in ("positions", "triangles", "normals", "texcoords", "colors"))


def recorded_scene(name: str, description: str, probes: tuple[str, ...], width: int,
                   height: int, replay_function: Callable[[Any], None],
                   names: Sequence[tuple[object, str]] = (),
                   programs: Mapping[str, ProgramSpec] | None = None,
                   samples: int = 1) -> Scene:
    """The :class:`~softpipe.oracle.scene.Scene` of what ``replay_function(ctx)`` calls
    on a :class:`Recorder` of ``width`` x ``height`` (``names`` and ``programs`` as for
    the Recorder)."""
    recorder = Recorder(width, height, names, programs)
    replay_function(recorder)
    return Scene(name, description, probes, width, height, tuple(recorder.calls),
                 meshes=recorder.meshes, textures=recorder.textures,
                 programs=recorder.programs, samples=samples)
