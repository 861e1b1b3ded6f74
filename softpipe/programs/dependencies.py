"""What a fragment program's compiled code depends on, as one hash: the key under which
its fragment loops are compiled and cached.

Numba reads a jitted function's globals when it compiles it and freezes them into the
machine code: a module constant, a global array, and the jitted helpers it calls (and
theirs). So the key covers, transitively, the bytecode of the program and of every
Python or jitted function it reaches through its globals, closure cells and module
attributes, and the value of every number, string, tuple or array it reads there.
Functions in softpipe's own files stop the walk: :data:`softpipe.compile_cache.SOURCES_HASH`
covers them. Changing any of it gives a new key, so a loop compiled against the old
value is never used again, in this process or from the disk cache (docs/reliability.md).
"""

from __future__ import annotations

import hashlib
import types

import numpy as np

from ..compile_cache import is_softpipe_source


def dependency_hash(function) -> str:
    """12 hex digits that change when ``function``'s code or anything it reads at
    compile time changes (module docstring)."""
    digest = hashlib.sha1()
    _visit_function(function, digest, set())
    return digest.hexdigest()[:12]


def _visit_function(function, digest, seen: set) -> None:
    function = getattr(function, "py_func", function)        # a Numba dispatcher's Python
    code = getattr(function, "__code__", None)
    if code is None or id(function) in seen:
        digest.update(f"<{_qualified(function)}>".encode())
        return
    seen.add(id(function))
    _visit_code(code, digest)
    if is_softpipe_source(code.co_filename):
        return
    names = _names(code)
    scope = function.__globals__
    for name in sorted(names):
        if name in scope:
            digest.update(name.encode())
            _visit_value(scope[name], names, digest, seen)
    for cell in function.__closure__ or ():
        try:
            _visit_value(cell.cell_contents, names, digest, seen)
        except ValueError:                                     # an empty cell
            digest.update(b"<empty cell>")


def _visit_code(code: types.CodeType, digest) -> None:
    """The bytecode, names and constants of ``code`` and of the code nested in it."""
    digest.update(code.co_code)
    digest.update(" ".join(code.co_names).encode())
    for constant in code.co_consts:
        if isinstance(constant, types.CodeType):
            _visit_code(constant, digest)
        elif isinstance(constant, frozenset):                  # set order varies by process
            digest.update(repr(sorted(map(repr, constant))).encode())
        else:
            digest.update(repr(constant).encode())


def _names(code: types.CodeType) -> set[str]:
    """Every global or attribute name ``code`` and its nested code read."""
    names = set(code.co_names)
    for constant in code.co_consts:
        if isinstance(constant, types.CodeType):
            names |= _names(constant)
    return names


def _visit_value(value, names: set[str], digest, seen: set) -> None:
    if isinstance(value, (bool, int, float, complex, str, bytes, type(None))):
        digest.update(repr(value).encode())
    elif isinstance(value, np.ndarray):
        digest.update(f"{value.dtype}{value.shape}".encode())
        digest.update(np.ascontiguousarray(value).tobytes())
    elif isinstance(value, np.generic):
        digest.update(repr(value).encode())
    elif isinstance(value, tuple):
        digest.update(f"tuple{len(value)}".encode())
        for item in value:
            _visit_value(item, names, digest, seen)
    elif isinstance(value, types.ModuleType):
        digest.update(value.__name__.encode())
        path = getattr(value, "__file__", None)
        if id(value) not in seen and not (path and is_softpipe_source(path)):
            seen.add(id(value))
            for name in sorted(names):                 # the attributes the code may read
                if name in vars(value):
                    digest.update(name.encode())
                    _visit_value(vars(value)[name], names, digest, seen)
    elif hasattr(value, "py_func") or isinstance(value, types.FunctionType):
        _visit_function(value, digest, seen)
    elif hasattr(value, "function") and hasattr(value, "kernel"):   # a FragmentProgram
        _visit_function(value.function, digest, seen)
    else:                                   # a class, a built-in: named, not its address
        digest.update(f"<{_qualified(value)}>".encode())


def _qualified(value) -> str:
    kind = value if isinstance(value, type) else type(value)
    name = getattr(value, "__qualname__", None) or getattr(value, "__name__", "")
    return f"{getattr(value, '__module__', None) or kind.__module__}.{name}:{kind.__name__}"
