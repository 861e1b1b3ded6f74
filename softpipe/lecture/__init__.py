"""The lecture's OpenGL listings and the scenes they draw, on top of the Context.

- :mod:`.mirror`: the stencil-buffer planar mirror, call for call (section 3a);
- :mod:`.shadow`: the projected planar shadow's RenderScene, its corrected order and the
  shadow cached in a texture (section 4);
- :mod:`.envmaps`: cube maps rendered by the pipeline (section 1b);
- :mod:`.environment`: the procedural courtyard those cube maps are rendered from;
- :mod:`.baking`: lighting baked into a texture for a static scene (section 2).

Each module keeps the listing's names (``drawFloor``, ``RenderScene``'s order) so that it
reads beside the slide; ``examples/`` has scripts that write them to PNG files.
"""

from . import mirror, shadow
from .baking import bake
from .environment import SUN_DIRECTION, WALL_COLORS, procedural_environment
from .envmaps import render_cube_map

__all__ = ["SUN_DIRECTION", "WALL_COLORS", "bake", "mirror", "procedural_environment",
           "render_cube_map", "shadow"]
