"""softpipe: a software rasterizer that follows OpenGL's rules, for learning and for
checking the classic real-time rendering techniques.

    import trimesh
    import softpipe as sp
    ctx = sp.Context(512, 512)
    ctx.enable(sp.DEPTH_TEST)
    ctx.draw(trimesh.creation.icosphere())

The GL enumerants are module attributes (``sp.DEPTH_TEST``), with GL's values.
"""

import os

# libgomp's default busy-wait makes Numba's 2 threads ~2x slower as soon as another
# process is busy (measured on a 2-core machine); passive waiting costs nothing measurable.
os.environ.setdefault("OMP_WAIT_POLICY", "passive")

from .compile_cache import use_keyed_numba_cache  # noqa: E402

use_keyed_numba_cache()             # before any cached Numba function is defined

from .constants import *  # noqa: E402,F401,F403  (GL enumerants)
from .context import Context  # noqa: E402
from .mesh import Mesh, as_mesh  # noqa: E402
from .programs import FragmentProgram, Program, VertexOutput, fragment_program  # noqa: E402

__version__ = "0.1.0"
__all__ = ["Context", "FragmentProgram", "Mesh", "Program", "VertexOutput", "as_mesh",
           "fragment_program"]
