"""Deprecated alias of the replays in :mod:`softpipe.lecture`: ``softpipe.examples.mirror``
is :mod:`softpipe.lecture.mirror` and ``softpipe.examples.shadow`` is
:mod:`softpipe.lecture.shadow`. Importing it warns (DeprecationWarning); it is kept for
one release."""

import sys
import warnings

from ..lecture import mirror, shadow

warnings.warn("softpipe.examples is deprecated; use softpipe.lecture.mirror and "
              "softpipe.lecture.shadow", DeprecationWarning, stacklevel=2)
sys.modules[__name__ + ".mirror"] = mirror
sys.modules[__name__ + ".shadow"] = shadow

__all__ = ["mirror", "shadow"]
