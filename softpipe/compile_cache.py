"""Where softpipe's compiled code is kept, and why it is keyed on all of softpipe's sources.

Numba's disk cache (``@njit(cache=True)``) checks only the file a function is defined in:
a cached function whose callee changed in another file (a sampler, a per-fragment
operation, a Cg library function) would keep running the old callee. So softpipe keys
its compiled code on a hash of every softpipe source file: Numba's cache goes to
``cache_dir() / "numba" / SOURCES_HASH`` (set as ``numba.config.CACHE_DIR`` when softpipe
is imported, unless ``NUMBA_CACHE_DIR`` is set, which then wins; other cached Numba
functions of the same process cache there too), and the generated fragment loops carry
the hash in their names. A changed softpipe compiles anew; nothing stale is loaded.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_PACKAGE = Path(__file__).parent
SOURCES_HASH = hashlib.sha1(b"".join(
    path.read_bytes() for path in sorted(_PACKAGE.rglob("*.py")))).hexdigest()[:12]
"""Changes whenever any of softpipe's sources changes."""


def cache_dir() -> Path:
    """Where generated loops and compiled code live: $SOFTPIPE_CACHE_DIR, else
    $XDG_CACHE_HOME/softpipe, else ~/.cache/softpipe."""
    root = os.environ.get("SOFTPIPE_CACHE_DIR")
    if root:
        return Path(root)
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(xdg) / "softpipe"


def use_keyed_numba_cache() -> None:
    """Point Numba's disk cache at this version's folder (module docstring)."""
    from numba.core import config

    if not os.environ.get("NUMBA_CACHE_DIR"):
        config.CACHE_DIR = str(cache_dir() / "numba" / SOURCES_HASH)
