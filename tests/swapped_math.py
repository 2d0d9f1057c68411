"""Run float code with another implementation of ``math``'s transcendental functions.

Some components compute on Python floats with ``math`` what a numpy version computes
with ufuncs, doing the same operations in the same order. Bit for bit they can only be
compared when both sides use one implementation of ``cos``, ``arccos``, ...: numpy's
SIMD kernels (AVX-512 ones, for instance) and the C library's scalar functions differ
in the last bit for a few per cent of inputs, and which kernels run depends on the CPU.
Inside ``numpy_math(module, ...)`` each named module's ``math`` is a namespace whose
transcendental functions are numpy's ufuncs on one float, the very code the numpy
version runs on a scalar in this process; the rest of ``math`` (``isnan``, ``inf``,
``sqrt``, which IEEE 754 rounds correctly everywhere) is ``math``'s own.

``math_off_by(ulps, module, ...)`` stands for another machine's C library: every
transcendental function of ``math`` returns its result moved by ``ulps`` units in the
last place, to check that a tolerance covers what another CPU would compute.
"""
from __future__ import annotations

import contextlib
import math
import types
from collections.abc import Iterator

import numpy as np

_UFUNCS = {"cos": np.cos, "sin": np.sin, "tan": np.tan, "acos": np.arccos, "asin": np.arcsin,
           "atan": np.arctan, "atan2": np.arctan2, "exp": np.exp, "log": np.log, "tanh": np.tanh,
           "hypot": np.hypot}


def _as_float(ufunc: np.ufunc):
    def call(*args: float) -> float:
        return float(ufunc(*args))
    call.__name__ = ufunc.__name__
    return call


def numpy_namespace() -> types.SimpleNamespace:
    """``math`` with its transcendental functions replaced by numpy's, on floats."""
    ns = types.SimpleNamespace(**{k: v for k, v in vars(math).items() if not k.startswith("__")})
    for name, ufunc in _UFUNCS.items():
        setattr(ns, name, _as_float(ufunc))
    return ns


def off_by_namespace(ulps: int) -> types.SimpleNamespace:
    """``math`` with its transcendental functions' results moved by ``ulps`` ulp."""
    ns = types.SimpleNamespace(**{k: v for k, v in vars(math).items() if not k.startswith("__")})
    towards = math.inf if ulps > 0 else -math.inf
    for name in _UFUNCS:
        def call(*args: float, f=getattr(math, name)) -> float:
            y = f(*args)
            for _ in range(abs(ulps)):
                y = math.nextafter(y, towards)
            return y
        setattr(ns, name, call)
    return ns


@contextlib.contextmanager
def numpy_math(*modules: types.ModuleType) -> Iterator[types.SimpleNamespace]:
    """Within the block, ``module.math`` is ``numpy_namespace()`` for each module given
    (each must use ``import math``); numpy's floating-point warnings are off, as ``math``
    raises none. Restored on exit."""
    with np.errstate(all="ignore"), _swapped(numpy_namespace(), modules) as ns:
        yield ns


@contextlib.contextmanager
def math_off_by(ulps: int, *modules: types.ModuleType) -> Iterator[types.SimpleNamespace]:
    """Within the block, ``module.math`` is ``off_by_namespace(ulps)`` for each module."""
    with _swapped(off_by_namespace(ulps), modules) as ns:
        yield ns


@contextlib.contextmanager
def _swapped(ns: types.SimpleNamespace, modules: tuple[types.ModuleType, ...]
             ) -> Iterator[types.SimpleNamespace]:
    for m in modules:
        if getattr(m, "math", None) is not math:
            raise TypeError(f"{m.__name__} does not use 'import math': its math cannot be swapped")
    try:
        for m in modules:
            m.math = ns
        yield ns
    finally:
        for m in modules:
            m.math = math
