"""Deprecated alias: the replays moved to :mod:`softpipe.lecture` (``softpipe.lecture.mirror``,
``softpipe.lecture.shadow``). This name stays for one release."""

import sys
import warnings

from ..lecture import mirror, shadow

warnings.warn("softpipe.examples is deprecated; use softpipe.lecture.mirror and "
              "softpipe.lecture.shadow", DeprecationWarning, stacklevel=2)
sys.modules[__name__ + ".mirror"] = mirror
sys.modules[__name__ + ".shadow"] = shadow

__all__ = ["mirror", "shadow"]
