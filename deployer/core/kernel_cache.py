"""Generated kernels on disk: written once under a key of everything they are compiled
from, loaded with numba's cache of their machine code.

The key hashes the generated source and, for each step function, what numba freezes
into the machine code: its bytecode, constants and names, the values of the globals and
closure cells it reads (numbers, strings, arrays), and the same of every function or
numba dispatcher it calls, recursively. A step edited since the last run, or a constant
it reads, gives another key, so a stale kernel is never loaded. The folder is the
user's cache (site-packages may be read-only): ``~/.cache/deployer/kernels``, or
``DEPLOYER_CACHE``.
"""
from __future__ import annotations

import hashlib
import importlib.util
import logging
import os
import sys
import time
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

log = logging.getLogger("deployer")

#: Environment variable naming the folder of the generated kernels.
CACHE_ENV = "DEPLOYER_CACHE"

_loaded: dict[str, Callable[..., Any]] = {}
_failed: dict[str, str] = {}      # key -> why it did not compile (not tried again)


class CompileFailed(RuntimeError):
    """The generated kernel did not compile; ``again`` tells a repeat of a known failure."""

    def __init__(self, reason: str, again: bool) -> None:
        super().__init__(reason)
        self.again = again


def cache_folder() -> Path:
    """Where generated kernels and numba's cache of them live."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "deployer" / "kernels"


def _value_key(value: Any, h: Any, seen: set[int]) -> None:
    if isinstance(value, (bool, int, float, complex, str, bytes, type(None))):
        h.update(repr(value).encode())
    elif isinstance(value, tuple):
        for v in value:
            _value_key(v, h, seen)
    elif isinstance(value, np.ndarray):
        h.update(value.tobytes() + repr((value.dtype, value.shape)).encode())
    elif isinstance(value, types.ModuleType):
        h.update(value.__name__.encode())
    elif isinstance(value, types.FunctionType) or hasattr(value, "py_func"):
        code_key(getattr(value, "py_func", value), h, seen)
    else:
        h.update(type(value).__qualname__.encode())


def _code_object_key(code: types.CodeType, h: Any) -> None:
    h.update(code.co_code + repr(code.co_names).encode())
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            _code_object_key(const, h)
        else:
            h.update(repr(const).encode())


#: Modules whose functions a step calls by name but whose code is not the step's: numba
#: compiles its own versions of them (and their bytecode would tie the key to their
#: release, and a set's repr in it to the hash seed).
_LIBRARIES = frozenset({"numpy", "math", "cmath", "numba", "scipy"})


def code_key(fn: Callable[..., Any], h: Any, seen: set[int]) -> None:
    """Feed ``h`` with what numba compiles of ``fn`` (see the module's docstring)."""
    if id(fn) in seen:
        return
    seen.add(id(fn))
    code = fn.__code__
    _code_object_key(code, h)
    names = set(code.co_names)
    for const in code.co_consts:                 # the names of nested code (comprehensions)
        if isinstance(const, types.CodeType):
            names |= set(const.co_names)
    modules = []
    for name in sorted(names):
        if name in fn.__globals__:
            h.update(name.encode())
            value = fn.__globals__[name]
            _value_key(value, h, seen)
            if isinstance(value, types.ModuleType) and value.__name__.split(".")[0] not in _LIBRARIES:
                modules.append(value)
    for module in modules:                       # helpers called as module.name
        for name in sorted(names):
            value = getattr(module, name, None)
            if isinstance(value, (types.FunctionType, np.ndarray, int, float)) or hasattr(value, "py_func"):
                h.update(f"{module.__name__}.{name}".encode())
                _value_key(value, h, seen)
    for cell in fn.__closure__ or ():
        try:
            _value_key(cell.cell_contents, h, seen)
        except ValueError:                       # an empty cell
            pass


_step_keys: dict[int, tuple[Callable[..., Any], str]] = {}


def step_key(fn: Callable[..., Any]) -> str:
    """A step's own key, once per function object (numba, too, freezes the globals a
    function reads when it first compiles it)."""
    entry = _step_keys.get(id(fn))
    if entry is None or entry[0] is not fn:
        h = hashlib.sha256(repr((fn.__module__, fn.__qualname__)).encode())
        code_key(fn, h, set())
        entry = _step_keys[id(fn)] = (fn, h.hexdigest())
    return entry[1]


def key_of(source: str, steps: list[Callable[..., Any]]) -> str:
    """The cache key of a kernel's source and the step functions it inlines."""
    h = hashlib.sha256(source.encode())
    for fn in steps:
        h.update(step_key(fn).encode())
    return h.hexdigest()[:24]


def load(source: str, steps: list[Callable[..., Any]], what: str) -> Callable[..., Any]:
    """The kernel ``source`` defines (its steps as the globals ``step0`` ...), from memory,
    from the cache folder or compiled now; CompileFailed if numba refuses it."""
    key = key_of(source, steps)
    if key in _loaded:
        return _loaded[key]
    if key in _failed:
        raise CompileFailed(_failed[key], again=True)
    from numba import njit
    folder = cache_folder()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"graph_{key}.py"
    cached = path.exists()
    if not cached or path.read_text() != source:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(source)
        tmp.replace(path)       # atomic: another process may be loading the same kernel
    log.info("%s %s into one kernel%s", "loading" if cached else "compiling", what,
             "" if cached else " (once: numba caches it for the next run)")
    start = time.perf_counter()
    name = f"deployer_graph_{key}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    compiled: dict[int, Any] = {}
    for i, fn in enumerate(steps):
        # globals of the kernel, one dispatcher per function (forty blocks of seven kinds
        # compile seven steps), inlined by numba: called, each costs ten times its work
        # (the peer loop: 1.5 us a tick against 0.15), though compiling takes longer
        if id(fn) not in compiled:
            compiled[id(fn)] = njit(inline="always", boundscheck=True)(fn)
        setattr(module, f"step{i}", compiled[id(fn)])
    sys.modules[name] = module
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    kernel = module.kernel
    try:
        kernel.compile(SIGNATURE)
    except Exception as exc:  # noqa: BLE001 - numba's typing errors are many classes
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        _failed[key] = f"{type(exc).__name__}: {first}"
        raise CompileFailed(_failed[key], again=False) from None
    log.info("the kernel is ready (%.1f s)", time.perf_counter() - start)
    _loaded[key] = kernel
    return kernel


#: The one signature of every generated kernel, ``kernel(k0, ticks, new, seen, trig, wrote,
#: P, X, F, B, L, O) -> (ticks done, component stopped at or -1, its status)``: compiled
#: eagerly, so that a failure shows before the first chunk, not inside it.
SIGNATURE = ("UniTuple(int64, 3)(int64, int64, boolean[::1], boolean[::1], boolean[::1], "
             "boolean[::1], float64[::1], float64[::1], int64[::1], float64[::1], float64[::1], "
             "float64[::1])")
