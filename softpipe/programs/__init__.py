"""Vertex and fragment programs: the fixed-function pair and the Cg ports of the lecture
(The Cg Tutorial, chapters 7 and 8), findable by their Cg example names.

| Cg example | softpipe | variants |
|---|---|---|
| C7E1v_reflection, C7E2f_reflection | :mod:`.reflection` | :func:`reflection_program` |
| C7E3v_refraction, C7E4f_refraction | :mod:`.refraction` | :func:`refraction_program` |
| C7E5v_dispersion, C7E6f_dispersion | :mod:`.dispersion` | :func:`dispersion_program` |
| C8E1v_bumpWall, C8E2f_bumpSurf | :mod:`.bump` | :func:`bump_program` |
"""

from importlib import import_module

from .fixed_function import FIXED_FUNCTION, fixed_function_vertex, lit_colors, vertex_color
from .program import FragmentProgram, Program, VertexOutput, fragment_program

_LECTURE = {
    "reflection": ("C7E1v_reflection", "C7E2f_reflection", "reflection_program"),
    "refraction": ("C7E3v_refraction", "C7E4f_refraction", "refraction_program"),
    "dispersion": ("C7E5v_dispersion", "C7E6f_dispersion", "dispersion_program"),
    "bump": ("C8E1v_bumpWall", "C8E2f_bumpSurf", "bump_program"),
    "decal": ("DECAL",),
    "baking": ("bake",),
}
_MODULE_OF = {name: module for module, names in _LECTURE.items() for name in names}


def __getattr__(name: str):
    """The lecture's programs, imported on first use: they sample textures, and the
    texture modules import the pipeline, which imports this package."""
    if name not in _MODULE_OF:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(f".{_MODULE_OF[name]}", __name__), name)


__all__ = ["FIXED_FUNCTION", "FragmentProgram", "Program", "VertexOutput",
           "fixed_function_vertex", "fragment_program", "lit_colors", "vertex_color",
           *_MODULE_OF]
