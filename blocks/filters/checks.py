"""Property checks and run-time input checks shared by the filter components.

Every refusal names the component, the property and the offending value; every run-time
complaint is logged once per start (a 1 kHz loop must not flood the log).
"""
from __future__ import annotations

import logging
from typing import Any

import numpy as np

from deployer.core import TaskContext
from deployer.core.types import all_finite

from .discretise import Discrete, above_nyquist, nyquist

log = logging.getLogger("deployer")


def _value(comp: TaskContext, prop: str) -> Any:
    return comp.property(prop).get()


def vector_size(comp: TaskContext, prop: str = "vector_size") -> int:
    """The component's vector size, which must be at least 1."""
    n = _value(comp, prop)
    comp.require(n >= 1, f"{comp.name}: property {prop} = {n} must be at least 1")
    return int(n)


def sampling_time(comp: TaskContext, prop: str = "sampling_time") -> float:
    """The component's sampling time [s], which must be positive and finite."""
    ts = _value(comp, prop)
    comp.require(bool(np.isfinite(ts)) and ts > 0,
                 f"{comp.name}: property {prop} = {ts:g} s must be a positive sampling time")
    return float(ts)


def sized(comp: TaskContext, prop: str, n: int, what: str = "vector_size") -> np.ndarray:
    """The array property ``prop``, which must have ``n`` finite entries."""
    v = np.asarray(_value(comp, prop), dtype=float)
    comp.require(v.size == n, f"{comp.name}: property {prop} has {entries(v.size)} "
                              f"({_show(v)}), {what} is {n}")
    for i, x in enumerate(v):
        comp.require(bool(np.isfinite(x)), f"{comp.name}: property {prop}[{i}] = {x:g} "
                                           "is not a finite number")
    return v.copy()


def frequencies(comp: TaskContext, prop: str, n: int, ts: float) -> np.ndarray:
    """The frequency property ``prop`` [Hz]: ``n`` entries, each > 0 and at most Nyquist."""
    f = sized(comp, prop, n)
    high = above_nyquist(f, ts)
    for i, v in enumerate(f):
        comp.require(v > 0, f"{comp.name}: property {prop}[{i}] = {v:g} Hz must be positive")
        comp.require(not high[i], f"{comp.name}: property {prop}[{i}] = {v:g} Hz is above "
                                  f"Nyquist ({nyquist(ts):g} Hz at sampling_time {ts:g} s)")
    return f


def dampings(comp: TaskContext, prop: str, n: int, pole: bool = False) -> np.ndarray:
    """The relative damping property ``prop`` [-]: ``n`` entries, each >= 0.

    A zero pole damping is accepted (with a warning): the filter rings undamped at its pole.
    """
    d = sized(comp, prop, n)
    for i, v in enumerate(d):
        comp.require(v >= 0, f"{comp.name}: property {prop}[{i}] = {v:g} must not be negative")
        if pole and v == 0:
            log.warning("%s: property %s[%d] = 0: the filter is undamped and will ring at its pole",
                        comp.name, prop, i)
    return d


def warn_passthrough(comp: TaskContext, disc: Discrete, props: dict[str, np.ndarray], ts: float,
                     what: str = "the filter") -> None:
    """Say which elements became pass-throughs because they were prewarped at Nyquist."""
    for i in np.flatnonzero(disc.passthrough):
        values = " and ".join(f"property {p}[{i}] = {v[i]:g} Hz" for p, v in props.items())
        log.warning("%s: %s: prewarp frequency at Nyquist (%g Hz at sampling_time %g s), so "
                    "%s is a pass-through (H = 1) for element %d", comp.name, values,
                    nyquist(ts), ts, what, i)


def entries(k: int) -> str:
    """``1 entry``, ``3 entries``."""
    return f"{k} entr{'y' if k == 1 else 'ies'}"


def _show(v: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:g}" for x in v[:6]) + (", ..." if v.size > 6 else "") + "]"


class InputGuard:
    """Turns run-time samples into vectors of the right size, complaining once per start
    (``TaskContext.report_once``)."""

    def __init__(self, comp: TaskContext) -> None:
        self.comp = comp

    def vector(self, port: str, sample: Any, n: int) -> np.ndarray | None:
        """``sample`` as a float vector of ``n`` entries (possibly NaN), or None if unusable."""
        try:
            x = np.asarray(sample, dtype=float)
        except (TypeError, ValueError):
            self.comp.report_once(f"{port}:type", f"input {port} received {type(sample).__name__}, "
                                                  f"not a vector of {n} doubles")
            return None
        if x.ndim != 1 or x.size != n:
            self.comp.report_once(f"{port}:size",
                                  f"input {port} received {x.size} values, expected {n}")
            return None
        return x

    def finite(self, port: str, x: np.ndarray) -> np.ndarray:
        """The mask of finite entries of ``x``; report the non-finite ones."""
        ok = np.isfinite(x)
        if not all_finite(x):
            i = int(np.flatnonzero(~ok)[0])
            self.comp.report_once(f"{port}:nan", f"input {port}[{i}] = {x[i]}: not a finite number")
        return ok
