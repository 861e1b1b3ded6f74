"""Where softpipe's compiled code is kept, and why it is keyed on all of softpipe's sources.

Numba's disk cache (``@njit(cache=True)``) checks only the file a function is defined in:
a cached function whose callee changed in another file (a sampler, a per-fragment
operation, a Cg library function) would keep running the old callee. So softpipe keys
its compiled code on a hash of every softpipe source file: a cache locator of its own
(:func:`install_keyed_cache`, run when softpipe is imported) puts the machine code of
every function defined in softpipe's files, and of the generated fragment loops, under
:func:`keyed_dir` (``cache_dir() / "numba" / SOURCES_HASH``), and the generated loops
carry the hash in their names. A changed softpipe compiles anew; nothing stale is
loaded. Other libraries' cached functions keep Numba's own locations: numba's
configuration is not changed.

A cache must never change an image or stop a draw (docs/reliability.md). So every file
Numba keeps under softpipe's folder is checked when read (``VerifiedCacheFile``:
a data file carries the SHA-256 of its contents), and one that cannot be read, is
truncated or garbled is deleted and compiled again, with one warning naming the folder;
a save that fails (a full disk) only warns. A cache folder that cannot be written (read
only, a parent that is a file) is replaced, for the process, by a temporary folder
deleted at exit (:func:`writable_cache_dir`), with one warning.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import pickle
import shutil
import tempfile
import warnings
from pathlib import Path
from typing import TypedDict

from .errors import CacheWarning

_PACKAGE = Path(__file__).parent
UNCOMPILED = ("oracle",)
"""Subpackages that Numba compiles nothing of (a test checks they never mention numba):
editing them keeps the compiled code."""
SOURCES_HASH = hashlib.sha1(b"".join(
    path.read_bytes() for path in sorted(_PACKAGE.rglob("*.py"))
    if path.relative_to(_PACKAGE).parts[0] not in UNCOMPILED)).hexdigest()[:12]
"""Changes whenever any of softpipe's sources that Numba may compile changes."""


def cache_dir() -> Path:
    """Where generated loops and compiled code live: $SOFTPIPE_CACHE_DIR, else
    $XDG_CACHE_HOME/softpipe, else ~/.cache/softpipe."""
    root = os.environ.get("SOFTPIPE_CACHE_DIR")
    if root:
        return Path(root)
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(xdg) / "softpipe"


_WRITABLE: dict[Path, Path] = {}
"""Each configured cache folder -> the folder compiled code goes to in this process:
itself, or a temporary stand-in where it cannot be written."""


def writable_cache_dir() -> Path:
    """:func:`cache_dir`, created, if it can be written; otherwise (read-only, a file in
    its path, no space) a temporary folder for this process, deleted at exit, with one
    warning: the draw goes on, compiling as if the cache were empty."""
    configured = cache_dir()
    usable = _WRITABLE.get(configured)
    if usable is None:
        try:
            (configured / "numba").mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryFile(dir=configured):
                pass
            usable = configured
        except OSError as error:
            usable = Path(tempfile.mkdtemp(prefix="softpipe-cache-"))
            atexit.register(shutil.rmtree, usable, ignore_errors=True)
            warnings.warn(f"softpipe: cannot write the compile cache {configured} "
                          f"({error.strerror or error}); compiling into {usable} for this "
                          f"process instead (set SOFTPIPE_CACHE_DIR to a writable folder)",
                          CacheWarning, stacklevel=2)
        _WRITABLE[configured] = usable
    return usable


def keyed_dir() -> Path:
    """Numba's cache for softpipe's functions and loops: one folder per SOURCES_HASH."""
    return writable_cache_dir() / "numba" / SOURCES_HASH


def is_softpipe_source(path: str) -> bool:
    """True for a file of the softpipe package or a loop generated into the cache."""
    resolved = Path(path).resolve()
    return any(resolved.is_relative_to(root.resolve())
               for root in (_PACKAGE, cache_dir(), *_WRITABLE.values()))


_WARNED: set[str] = set()


def warn_cache_file(path: str | Path, problem: str) -> None:
    """The one warning per cache folder that a file in it was unusable (and is rebuilt)
    or could not be saved."""
    folder = str(Path(path).parent)
    if folder not in _WARNED:
        _WARNED.add(folder)
        warnings.warn(f"softpipe: compile cache file {path} {problem}; softpipe compiles "
                      f"what it needs without it (cache folder {folder})", CacheWarning,
                      stacklevel=3)


def _verified_cache_file(base: type) -> type:
    """Numba's index-and-data cache file class ``base`` (``IndexDataCacheFile``), checked
    where it lies under softpipe's cache (module docstring); elsewhere unchanged."""

    class VerifiedCacheFile(base):
        softpipe = True

        def __init__(self, cache_path, filename_base, source_stamp):
            super().__init__(cache_path, filename_base, source_stamp)
            self._verified = is_softpipe_source(cache_path)

        def _load_index(self):
            if not self._verified:
                return super()._load_index()
            try:
                overloads = super()._load_index()
                if isinstance(overloads, dict):
                    return overloads
                error = "holds no index"
            except Exception as exception:       # truncated, garbled, unreadable
                error = f"cannot be read ({type(exception).__name__})"
            self._discard(self._index_path, error)
            return {}

        def _save_data(self, name, data):
            if not self._verified:
                return super()._save_data(name, data)
            payload = self._dump(data)
            path = self._data_path(name)
            try:
                with self._open_for_write(path) as f:
                    f.write(hashlib.sha256(payload).digest() + payload)
            except OSError as error:
                warn_cache_file(path, f"could not be saved ({error.strerror or error})")

        def _save_index(self, overloads):
            try:
                super()._save_index(overloads)
            except OSError as error:
                if not self._verified:
                    raise
                warn_cache_file(self._index_path,
                                f"could not be saved ({error.strerror or error})")

        def _load_data(self, name):
            if not self._verified:
                return super()._load_data(name)
            path = self._data_path(name)
            with open(path, "rb") as f:
                digest, payload = f.read(32), f.read()
            if hashlib.sha256(payload).digest() != digest:
                self._discard(path, "is truncated or garbled")
                raise OSError("a softpipe cache file failed its check")   # load() -> None
            try:
                return pickle.loads(payload)
            except Exception as exception:
                self._discard(path, f"cannot be read ({type(exception).__name__})")
                raise OSError("a softpipe cache file could not be unpickled") from None

        def _discard(self, path: str, problem: str) -> None:
            warn_cache_file(path, problem)
            try:
                os.unlink(path)
            except OSError:
                pass

    return VerifiedCacheFile


def install_keyed_cache() -> None:
    """Make Numba cache softpipe's functions under :func:`keyed_dir`, and nothing else
    there: a locator tried before Numba's own ones that accepts only softpipe's files
    (Numba's locators decide where a cache lives; the classes and the list they are
    kept in are Numba's internals, the same since 0.5x), and Numba's cache file class
    checked there (``VerifiedCacheFile``, the same for other folders)."""
    from numba.core import caching

    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # type: ignore[attr-defined]  # numba < 0.61
    if any(getattr(cls, "softpipe", False) for cls in impl._locator_classes):
        return
    # replacing Numba's class by a subclass is the point: mypy refuses any such assignment
    caching.IndexDataCacheFile = _verified_cache_file(  # type: ignore[misc, assignment]
        caching.IndexDataCacheFile)

    class SoftpipeCacheLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
        softpipe = True

        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            self._cache_path = str(keyed_dir() / self.get_suitable_cache_subpath(py_file))

        def get_cache_path(self):
            return self._cache_path

        @classmethod
        def from_function(cls, py_func, py_file):
            if not is_softpipe_source(py_file):
                return None
            return super().from_function(py_func, py_file)

    impl._locator_classes.insert(0, SoftpipeCacheLocator)


def _size(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file()) if path.is_dir() \
        else path.stat().st_size


def stale_entries() -> list[Path]:
    """What no draw of this softpipe can use: the Numba folders of other SOURCES_HASH
    values, and generated loops whose machine code is not under :func:`keyed_dir`
    (loops of other versions; a current one that was never compiled is rebuilt)."""
    numba_root = cache_dir() / "numba"
    stale = [folder for folder in sorted(numba_root.glob("*"))
             if folder.is_dir() and folder.name != SOURCES_HASH]
    compiled = compiled_loops()
    stale += [loop for loop in sorted(cache_dir().glob("softpipe_loop_*.py"))
              if loop.stem not in compiled]
    return stale


def compiled_loops() -> set[str]:
    """The module names of the generated loops whose machine code is cached under
    :func:`keyed_dir` (Numba's index file of a loop's ``rasterize`` is named
    ``<module>.rasterize-<line>.py<version>.nbi``)."""
    return {path.name.split(".rasterize-")[0]
            for path in keyed_dir().rglob("*.rasterize-*.nbi")}


class CacheInfo(TypedDict):
    """What :func:`cache_info` reports (sizes in bytes)."""

    folder: str
    bytes: int
    sources_hash: str
    stale_entries: int
    stale_bytes: int


def cache_info() -> CacheInfo:
    """The cache folder, its size in bytes, the current key and how much is stale."""
    root = cache_dir()
    stale = stale_entries() if root.is_dir() else []
    return {"folder": str(root), "bytes": _size(root) if root.is_dir() else 0,
            "sources_hash": SOURCES_HASH, "stale_entries": len(stale),
            "stale_bytes": sum(_size(path) for path in stale)}


def clear_cache(stale_only: bool = False) -> int:
    """Delete the whole cache folder (or, with ``stale_only``, :func:`stale_entries`);
    returns the bytes freed. Safe while no softpipe process is drawing: anything deleted
    is compiled again when next needed."""
    root = cache_dir()
    if not root.is_dir():
        return 0
    doomed = stale_entries() if stale_only else [root]
    freed = sum(_size(path) for path in doomed)
    for path in doomed:
        if path.is_dir():
            shutil.rmtree(path)
        else:
            path.unlink()
    return freed
