"""The golden scenes, by name: each module adds its scenes with :func:`golden`.

``SCENES[name]()`` builds a scene (meshes and textures are made once per process and
shared); :func:`all_scenes` builds the whole suite in its fixed order.
"""

from __future__ import annotations

from collections.abc import Callable

from ..scene import Scene

SCENES: dict[str, Callable[[], Scene]] = {}


def golden(function: Callable[[], Scene]) -> Callable[[], Scene]:
    """Register ``function`` under its scene's name (the function's, ``_`` as ``-``)."""
    name = function.__name__.replace("_", "-")
    if name in SCENES:
        raise ValueError(f"two golden scenes named {name!r}")
    SCENES[name] = function
    return function


def all_scenes() -> list[Scene]:
    """Every scene of the suite, in registration order."""
    return [make() for make in SCENES.values()]


# each module registers its scenes; the suite's order: the GL rules, then the techniques,
# then the lecture's listings
from . import rasterization, fragment_ops  # noqa: E402, F401, I001
from . import reflection, environment_maps, mipmaps, refraction, bump  # noqa: E402, F401, I001
from . import shadows, listings  # noqa: E402, F401, I001
