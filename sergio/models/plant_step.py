"""Running a plant's per-cycle function (base_step, torso_step) compiled or as Python.

The plant says which with its ``compiled`` attribute (the bus sets it from the engine's
mode, ``--no-jit``). Compiled means numba, cached on disk (deployer.core.kernel); where
numba cannot type a call (a state array of another dtype, say) the function runs as
Python, with one warning.
"""
from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

import numpy as np

from deployer.core.kernel import compiled_step, refused

log = logging.getLogger("deployer")
_python_only: set[int] = set()


def run(fn: Callable[..., None], compiled: bool, *args: Any) -> None:
    """``fn(*args)``, compiled when ``compiled`` and numba can."""
    if compiled and id(fn) not in _python_only:
        jitted = compiled_step(fn)
        if jitted is not None:
            try:
                return jitted(*args)
            except Exception as exc:  # noqa: BLE001 - numba's typing errors are many classes
                if not refused(exc):
                    raise
                _python_only.add(id(fn))
                log.warning("%s: numba cannot compile it for these arguments (%s); it runs as "
                            "Python", fn.__qualname__, str(exc).strip().splitlines()[0])
    return fn(*args)


def state_array(a: Any) -> np.ndarray:
    """``a`` as the writable, contiguous float64 array the function updates in place
    (itself when it is one already)."""
    if type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous and a.flags.writeable:
        return a
    return np.array(a, dtype=float)
