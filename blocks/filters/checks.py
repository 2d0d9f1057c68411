"""What the filter components share about their properties and their bad samples.

The validity of a property is declared on it (``Property(..., check=...)``) and checked
by the core: before configure for the design properties (``structural``), before start,
and on every write while the component runs. This module holds the rules the
declarations name (a frequency at most Nyquist at ``sampling_time``), the warnings a
valid but unusual design earns at configure, and the report of a non-finite sample.
Every message names the component, the property (or port) and the offending value.
"""
from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np

from deployer.core import Property, TaskContext

from .discretise import Discrete, above_nyquist, at_nyquist, nyquist

log = logging.getLogger("deployer")


def _sampling_time(comp: Any) -> float | None:
    """The component's ``sampling_time`` if it is valid; else None (its own rule says so)."""
    ts = comp.sampling_time
    return ts if math.isfinite(ts) and ts > 0 else None


def at_most_nyquist(comp: Any, f: np.ndarray) -> str | None:
    """Rule: every frequency [Hz] at most Nyquist at the component's ``sampling_time``.

    Exactly at Nyquist is accepted: the element becomes a pass-through, which configure
    reports (``warn_passthrough``).
    """
    ts = _sampling_time(comp)
    if ts is None:
        return None
    high = np.flatnonzero(above_nyquist(f, ts))
    if high.size == 0:
        return None
    i = int(high[0])
    return f"[{i}] = {f[i]:g} Hz is above Nyquist ({nyquist(ts):g} Hz at sampling_time {ts:g} s)"


def below_nyquist(comp: Any, f: np.ndarray) -> str | None:
    """Rule: every frequency [Hz] strictly below Nyquist (a controller may not become a
    pass-through: a PID's derivative pole)."""
    problem = at_most_nyquist(comp, f)
    ts = _sampling_time(comp)
    if problem or ts is None:
        return problem
    at = np.flatnonzero(at_nyquist(f, ts))
    if at.size == 0:
        return None
    i = int(at[0])
    return (f"[{i}] = {f[i]:g} Hz is at Nyquist ({nyquist(ts):g} Hz at sampling_time {ts:g} s): "
            "a PID needs it below Nyquist")


def frequencies(doc: str, check: Any = at_most_nyquist) -> Property:
    """A design property of ``vector_size`` frequencies [Hz], each > 0 and (``check``) at
    most Nyquist; structural: configure designs the filters from it."""
    return Property("array", [], doc, unit="Hz", size="vector_size", positive=True, check=check,
                    structural=True)


def dampings(doc: str) -> Property:
    """A design property of ``vector_size`` relative dampings [-], each >= 0; structural."""
    return Property("array", [], doc, unit="-", size="vector_size", min=0.0, structural=True)


def warn_undamped(comp: TaskContext, prop: str, d: np.ndarray) -> None:
    """Say which elements have a zero pole damping: valid, but they ring at their pole."""
    for i in np.flatnonzero(np.asarray(d) == 0):
        log.warning("%s: property %s[%d] = 0: the filter is undamped and will ring at its pole",
                    comp.name, prop, i)


def warn_passthrough(comp: TaskContext, disc: Discrete, props: dict[str, np.ndarray], ts: float,
                     what: str = "the filter") -> None:
    """Say which elements became pass-throughs because they were prewarped at Nyquist."""
    for i in np.flatnonzero(disc.passthrough):
        values = " and ".join(f"property {p}[{i}] = {v[i]:g} Hz" for p, v in props.items())
        log.warning("%s: %s: prewarp frequency at Nyquist (%g Hz at sampling_time %g s), so "
                    "%s is a pass-through (H = 1) for element %d", comp.name, values,
                    nyquist(ts), ts, what, i)
