"""softpipe's own exceptions: errors that are not about one argument of a call (those
are ValueError and TypeError naming the argument, :mod:`softpipe.validation`)."""

from __future__ import annotations


class SoftpipeError(RuntimeError):
    """Base class of the errors below."""


class FragmentProgramError(SoftpipeError):
    """A fragment program failed in a draw: Numba could not compile it for the draw's
    arguments (it returns something other than four numbers, writes to a uniform), or
    it raised (an index out of an array's bounds, a ``raise`` of its own). The message
    names the program; for an exception, also the pixel and the program's own
    exception, which is this error's ``__cause__``, and the draw changed no pixel."""


class ForkedProcessError(SoftpipeError):
    """A process forked from one whose parallel kernels had run on GNU OpenMP tried to
    draw: libgomp's threads do not survive ``fork()`` (see :mod:`softpipe.fork_safety`)."""


class CacheWarning(RuntimeWarning):
    """The compile cache could not be used as it is: a file in it was damaged (and is
    compiled again), a save failed, or its folder cannot be written (a temporary one
    stands in). The draw goes on; the message names the folder."""
