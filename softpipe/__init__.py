"""softpipe: a software rasterizer that follows OpenGL's rules, for learning and for
checking the classic real-time rendering techniques::

    import trimesh
    import softpipe as sp
    ctx = sp.Context(512, 512)
    ctx.enable(sp.DEPTH_TEST)
    ctx.draw(trimesh.creation.icosphere())

The GL enumerants are module attributes (``sp.DEPTH_TEST``), with GL's values.

Importing softpipe changes one thing in the process environment, loudly here:
``OMP_WAIT_POLICY`` is set to ``passive`` unless you set it (libgomp's default
busy-waiting makes the fragment loop's 2 threads about 2x slower as soon as another
process uses a core; passive waiting costs nothing measurable). Set it before importing
softpipe to choose otherwise. softpipe's compiled code is cached under its own folder
(:mod:`softpipe.compile_cache`); Numba's configuration is left as it is.
"""

import os

os.environ.setdefault("OMP_WAIT_POLICY", "passive")   # read when libgomp starts: see above

from .compile_cache import install_keyed_cache  # noqa: E402

install_keyed_cache()               # before any cached Numba function is compiled

from ._version import __version__ as __version__  # noqa: E402  (re-exported)
from .constants import *  # noqa: E402,F401,F403  (GL enumerants)
from .context import Context  # noqa: E402
from .mesh import Mesh, as_mesh  # noqa: E402
from .programs import FragmentProgram, Program, VertexOutput, fragment_program  # noqa: E402

__all__ = ["Context", "FragmentProgram", "Mesh", "Program", "VertexOutput", "as_mesh",
           "fragment_program"]
