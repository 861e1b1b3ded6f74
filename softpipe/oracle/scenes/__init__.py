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


from . import reflection  # noqa: E402, F401, I001  (each module registers its scenes)
from . import fragment_ops, listings, rasterization  # noqa: E402, F401
