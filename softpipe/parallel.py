"""One executor for embarrassingly parallel work: ``function(item)`` for every item, in
this process, in local worker processes (``workers``) or on an existing Dask distributed
cluster (``scheduler``), the results in the order of the items whatever ran them
(docs/report.md, "Running on several workers or a Dask cluster").

Local workers are started by "forkserver" (or "spawn" where there is none), never by a
plain ``fork()`` of a process that may already have drawn: GNU OpenMP's threads, which
softpipe's kernels run on, do not survive it (:mod:`softpipe.fork_safety`). Each worker
inherits the environment, so ``SOFTPIPE_CACHE_DIR`` and the compiled code in it, and
runs ``cores // workers`` Numba threads so that the workers share the cores instead of
oversubscribing them. A local worker unpickles ``function`` by reference: it must be
importable (a module-level function, or a ``functools.partial`` of one); Dask sends it
by value (cloudpickle).
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_EXCEPTION, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from typing import Any, Protocol

CONNECT_TIMEOUT_S = 5.0
"""How long a command waits for ``--scheduler`` to answer before refusing it."""

DASK_EXTRA = "pip install 'softpipe[dask]'"


class ProgressBar(Protocol):
    def show(self, done: float, label: str) -> None: ...


class WorkerError(RuntimeError):
    """``function(item)`` raised: the message names the item and the error, which is
    this one's ``__cause__`` (with the worker's traceback where a worker ran it)."""

    def __init__(self, item_name: str, error: BaseException):
        super().__init__(f"{item_name}: {type(error).__name__}: {error}")
        self.item_name = item_name


def item_name(item: object) -> str:
    """What messages call ``item``: its ``name`` attribute where it has a str one, else
    ``str(item)``."""
    name = getattr(item, "name", None)
    return name if isinstance(name, str) else str(item)


def check_executor(workers: object, scheduler: object) -> None:
    """TypeError/ValueError naming ``workers`` or ``scheduler`` unless ``workers`` is an
    int >= 1 and ``scheduler`` None or a str, with ``workers`` 1 where there is a
    scheduler (the cluster's workers are its own)."""
    if not isinstance(workers, int) or isinstance(workers, bool):
        raise TypeError(f"workers: expected an int, got {type(workers).__name__}")
    if workers < 1:
        raise ValueError(f"workers: at least 1, got {workers}")
    if scheduler is not None:
        if not isinstance(scheduler, str):
            raise TypeError(f"scheduler: expected an address str such as "
                            f"'tcp://host:8786', got {type(scheduler).__name__}")
        if workers != 1:
            raise ValueError(f"workers: leave it at 1 with a scheduler (the cluster's "
                             f"workers run the items), got {workers}")


def threads_per_worker(workers: int) -> int:
    """The Numba threads each of ``workers`` local processes runs: the cores shared out."""
    return max(1, (os.cpu_count() or 1) // workers)


def run_all(function: Callable[[Any], Any], items: Iterable[Any], *, workers: int = 1,
            scheduler: str | None = None, progress: ProgressBar | None = None) -> list:
    """``[function(item) for item in items]``, in the order of ``items``: in this process
    (``workers=1``, no ``scheduler``), in ``workers`` local processes, or on the Dask
    cluster whose scheduler is at ``scheduler`` (``"tcp://host:port"``; needs the extra
    ``dask``). The first item that raises stops the run with a :class:`WorkerError`
    naming it. ``progress.show(done, label)`` is called as results arrive."""
    check_executor(workers, scheduler)
    items = list(items)
    if progress is not None:
        progress.show(0, f"{len(items)} items")
    if scheduler is not None:
        return _on_dask(function, items, scheduler, progress)
    if workers == 1 or len(items) <= 1:
        results = []
        for index, item in enumerate(items):
            try:
                results.append(function(item))
            except Exception as error:
                raise WorkerError(item_name(item), error) from error
            if progress is not None:
                progress.show(index + 1, item_name(item))
        return results
    return _on_processes(function, items, min(workers, len(items)), progress)


def _set_threads(threads: int) -> None:
    import numba
    numba.set_num_threads(min(threads, numba.get_num_threads()))


def _start_method() -> str:
    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


def _collect(futures: dict, items: list, progress: ProgressBar | None,
             done_of: Callable[[Iterable], Iterable]) -> list:
    """The futures' results in the order of ``items`` (``futures``: future -> index),
    taken as ``done_of`` yields them; the first error as a :class:`WorkerError`."""
    results: list = [None] * len(items)
    for count, future in enumerate(done_of(futures), 1):
        index = futures[future]
        try:
            results[index] = future.result()
        except Exception as error:
            raise WorkerError(item_name(items[index]), error) from error
        if progress is not None:
            progress.show(count, item_name(items[index]))
    return results


def _as_done(futures: Iterable[Future]) -> Iterable[Future]:
    """concurrent.futures' futures as they finish; all of them at the first error."""
    pending = set(futures)
    while pending:
        done, pending = wait(pending, return_when=FIRST_EXCEPTION)
        failed = [f for f in done if f.exception() is not None]
        yield from failed or done


def _on_processes(function, items: list, workers: int, progress) -> list:
    context = multiprocessing.get_context(_start_method())
    with ProcessPoolExecutor(workers, mp_context=context, initializer=_set_threads,
                             initargs=(threads_per_worker(workers),)) as pool:
        futures = {pool.submit(function, item): k for k, item in enumerate(items)}
        try:
            return _collect(futures, items, progress, _as_done)
        except BaseException:
            pool.shutdown(cancel_futures=True)
            raise


def _client(scheduler: str, timeout: float | None = None):
    try:
        from dask.distributed import Client
        from distributed.comm.addressing import get_address_host_port
    except ImportError as error:
        raise ImportError(f"scheduler: a Dask cluster needs the extra dask "
                          f"({DASK_EXTRA}): {error}") from error
    try:            # before a Client: a half-made one hangs 10 s at exit
        get_address_host_port(scheduler)
    except ValueError as error:
        raise ValueError(f"scheduler: expected an address such as tcp://host:8786, got "
                         f"{scheduler!r} ({error})") from None
    options = {} if timeout is None else {"timeout": timeout}   # None: dask's configured one
    return Client(scheduler, set_as_default=False, **options)


def _on_dask(function, items: list, scheduler: str, progress) -> list:
    with _client(scheduler) as client:
        from dask.distributed import as_completed
        futures = client.map(function, items, pure=False)
        order = {future: k for k, future in enumerate(futures)}
        try:
            return _collect(order, items, progress,
                            lambda futures: as_completed(futures, loop=client.loop))
        finally:
            client.cancel(futures)


@dataclass(frozen=True)
class Executor:
    """Where a command runs its items: ``workers`` local processes (1: this process) or
    the Dask cluster at ``scheduler``; made by :func:`executor_from_args`."""

    workers: int = 1
    scheduler: str | None = None

    def map(self, function: Callable[[Any], Any], items: Iterable[Any],
            progress: ProgressBar | None = None) -> list:
        """:func:`run_all` on this executor."""
        return run_all(function, items, workers=self.workers, scheduler=self.scheduler,
                       progress=progress)

    def describe(self) -> str:
        """Where the items run, in words."""
        if self.scheduler is not None:
            return f"on the Dask cluster at {self.scheduler}"
        if self.workers == 1:
            return "in one process"
        return (f"in {self.workers} local worker processes of "
                f"{threads_per_worker(self.workers)} Numba threads each")


def add_executor_arguments(parser: argparse.ArgumentParser) -> None:
    """``--workers N`` and ``--scheduler ADDRESS``, the same on every command."""
    parser.add_argument("--workers", type=int, default=1, metavar="N",
                        help="run the items in N local worker processes (default 1: in "
                             "this process; timings are best with 1)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run them on the Dask distributed cluster whose scheduler is "
                             "at ADDRESS, e.g. tcp://host:8786 (the extra dask)")


def executor_from_args(parser: argparse.ArgumentParser, args: argparse.Namespace) -> Executor:
    """The :class:`Executor` of ``--workers`` and ``--scheduler``, checked before any
    work: exit 2 with one line (``parser.error``) for a count below 1, both options at
    once, a scheduler without dask installed, or one that does not answer within
    :data:`CONNECT_TIMEOUT_S`."""
    if args.workers < 1:
        parser.error(f"--workers: at least 1 process, got {args.workers}")
    if args.scheduler is None:
        return Executor(args.workers)
    if args.workers != 1:
        parser.error("--workers and --scheduler: give one (a cluster's workers are its own)")
    try:
        with _client(args.scheduler, timeout=CONNECT_TIMEOUT_S):
            pass
    except ImportError:
        parser.error(f"--scheduler: a Dask cluster needs the extra dask: {DASK_EXTRA}")
    except ValueError as error:                     # an address with no port, say
        parser.error(f"--{error}")
    except Exception as error:  # distributed raises OSError, TimeoutError, ValueError ...
        reason = (str(error) or type(error).__name__).splitlines()[0]
        parser.error(f"--scheduler {args.scheduler}: cannot connect ({reason})")
    return Executor(scheduler=args.scheduler)
