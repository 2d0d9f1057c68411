"""The library's one rule for a vector of doubles that arrives on an input port.

RTT checks the *type* of a connection, never the size of a vector: sizes are data. A
TU/e component indexes its own ``vector_size`` elements of whatever arrives, which in
C++ reads past the end of a shorter vector (undefined behaviour). SERGIO's own base
script relies on it: the Controller's 3-element ``jointErrors`` feed a 4-channel
``SecondOrderLowPasses``, whose 4 elements feed a Safety with ``Nj = 3``.

The nearest safe behaviour, and ours, for every component of the library:

- a shorter vector: the missing elements read as 0;
- a longer vector: the extra elements are ignored;
- a sample that is not a vector of numbers at all reads as NaN, an invalid value: the
  component computes on, writes NaN, and the safeties downstream trip on it;
- NaN and inf are values too: the maths carries them to the output (a filter keeps its
  state clean), so a bad sample is never dropped in silence.

Each mismatch is reported once per start, naming the port, both sizes and the rule. A
safety is strict where the other components are lenient: it checks its first ``Nj``
elements and trips when fewer arrive (``short="refuse"``).
"""
from __future__ import annotations

import logging
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .types import describe

if TYPE_CHECKING:
    from .component import TaskContext

#: What ``conform`` does with a vector shorter than expected.
PAD, REFUSE = "pad", "refuse"

#: One sentence per case, used in every component's report (docs/script-language.md).
RULE_SHORT = "the missing elements read as 0"
RULE_LONG = "the extra elements are ignored"
RULE_INVALID = "it reads as NaN (invalid), so the safeties downstream trip"


def conform(comp: TaskContext, port: str, sample: Any, n: int, short: str = PAD) -> np.ndarray | None:
    """``sample`` as a 1-D float vector of exactly ``n`` elements, by the rule above.

    Returns None only with ``short="refuse"`` and fewer than ``n`` elements (the caller,
    a safety, trips). NaN and inf entries are kept. The fast path (a float vector of
    the right size, every tick of a control loop) returns ``sample`` itself: samples are
    never mutated after they are written (core/msgs.py).
    """
    if type(sample) is np.ndarray and sample.ndim == 1 and sample.dtype == np.float64:
        x = sample
    elif sample is None:
        comp.report_once(f"{port}:type", f"input {port} received nothing (None), not {n} doubles: "
                         f"{RULE_INVALID}", logging.ERROR)
        return invalid(n)
    else:
        try:
            x = np.asarray(sample, dtype=float)
        except (TypeError, ValueError):
            comp.report_once(f"{port}:type", f"input {port} received {describe(sample)}, not {n} "
                             f"doubles: {RULE_INVALID}", logging.ERROR)
            return invalid(n)
        if x.ndim != 1:
            x = x.ravel()
    size = x.size
    if size == n:
        return x
    if size < n:
        if short == REFUSE:
            return None
        comp.report_once(f"{port}:size", f"input {port} received {size} values where {n} are "
                         f"expected: {RULE_SHORT} (RTT checks the type of a connection, not "
                         "the size)")
        out = np.zeros(n)
        out[:size] = x
        return out
    comp.report_once(f"{port}:size", f"input {port} received {size} values where {n} are "
                     f"expected: {RULE_LONG} (RTT checks the type of a connection, not the size)")
    return x[:n].copy()


def invalid(n: int) -> np.ndarray:
    """The invalid output of ``n`` elements: NaN, on which every safety trips."""
    return np.full(n, math.nan)


def report_nonfinite(comp: TaskContext, port: str, xs: list[float], consequence: str) -> None:
    """Report, once per start, the first non-finite entry of the sample ``xs`` of ``port``
    and what the component does with it."""
    for i, v in enumerate(xs):
        if not math.isfinite(v):
            comp.report_once(f"{port}:nan", f"input {port}[{i}] = {v}: not a finite number; "
                             f"{consequence}")
            return
