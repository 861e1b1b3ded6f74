"""Vertex and fragment programs: the fixed-function pair and the Cg ports of the lecture
(The Cg Tutorial, chapters 7 and 8), findable by their Cg example names.

==================================  ===================  ============================
Cg example                          softpipe             variants
==================================  ===================  ============================
C7E1v_reflection, C7E2f_reflection  :mod:`.reflection`   :func:`reflection_program`
C7E3v_refraction, C7E4f_refraction  :mod:`.refraction`   :func:`refraction_program`
C7E5v_dispersion, C7E6f_dispersion  :mod:`.dispersion`   :func:`dispersion_program`
C8E1v_bumpWall, C8E2f_bumpSurf      :mod:`.bump`         :func:`bump_program`
==================================  ===================  ============================
"""

from .bump import C8E1v_bumpWall, C8E2f_bumpSurf, bump_program
from .decal import DECAL
from .dispersion import C7E5v_dispersion, C7E6f_dispersion, dispersion_program
from .fixed_function import FIXED_FUNCTION, fixed_function_vertex, lit_colors, vertex_color
from .program import FragmentProgram, Program, VertexOutput, fragment_program
from .reflection import C7E1v_reflection, C7E2f_reflection, reflection_program
from .refraction import C7E3v_refraction, C7E4f_refraction, refraction_program

__all__ = ["DECAL", "FIXED_FUNCTION", "C7E1v_reflection", "C7E2f_reflection",
           "C7E3v_refraction", "C7E4f_refraction", "C7E5v_dispersion", "C7E6f_dispersion",
           "C8E1v_bumpWall", "C8E2f_bumpSurf", "FragmentProgram", "Program", "VertexOutput",
           "bump_program", "dispersion_program", "fixed_function_vertex", "fragment_program",
           "lit_colors", "reflection_program", "refraction_program", "vertex_color"]
