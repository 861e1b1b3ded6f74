"""Drawing in a forked process: refused with a clear error where it would kill the
process.

softpipe's kernels run in parallel on Numba's threading layer, GNU OpenMP (libgomp) on
Linux. libgomp's thread pool does not survive ``fork()``: once the parent has run a
parallel kernel, Numba terminates a forked child at its first parallel kernel
("fork() called from a process already using GNU OpenMP"), and a
``multiprocessing.Pool`` whose workers die that way never returns. So a child forked
after that point is marked (``os.register_at_fork``), and :func:`check_not_forked`,
called before softpipe starts a parallel kernel, raises
:class:`~softpipe.errors.ForkedProcessError` there instead, which the pool hands back
to the parent. Children forked before the parent's first draw, and the "spawn" and
"forkserver" start methods, draw normally (docs/reliability.md).
"""

from __future__ import annotations

import os

from .errors import ForkedProcessError

_forked_after_openmp = False


def _mark_child() -> None:
    global _forked_after_openmp
    from numba.np.ufunc import parallel
    if parallel._is_initialized and parallel.threading_layer() == "omp":
        from numba.np.ufunc import omppool  # type: ignore[attr-defined]  # a C extension
        _forked_after_openmp = omppool.openmp_vendor == "GNU"


os.register_at_fork(after_in_child=_mark_child)


def check_not_forked() -> None:
    """Raise :class:`~softpipe.errors.ForkedProcessError` in a process forked after its
    parent ran a parallel kernel on GNU OpenMP, instead of being killed by it."""
    if _forked_after_openmp:
        raise ForkedProcessError(
            "this process was forked from one that had already drawn with softpipe, and "
            "the GNU OpenMP threads softpipe's kernels run on do not survive fork(). Use "
            "multiprocessing.get_context('forkserver') or get_context('spawn') (or create "
            "the pool before the first draw), or set NUMBA_THREADING_LAYER=workqueue "
            "before importing softpipe")
