"""softpipe as the oracle for GPU variants: the golden-scene suite (docs/oracle.md).

- :mod:`.scene`: a scene as data; :mod:`.scenes`: the suite;
- :mod:`.replay`: draw a scene on softpipe or the GL device;
- :mod:`.bundle`: export scenes as portable bundles and read them back.
"""

from .bundle import SUITE_VERSION
from .scene import ProgramSpec, Scene

__all__ = ["SUITE_VERSION", "ProgramSpec", "Scene"]
