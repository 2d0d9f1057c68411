"""Judging a fault run: was the fault detected, how fast was the robot made safe, what
did the boards still output, were there false trips. Used by ``scripts/fault_campaign.py``
and by tests that assert a reaction time.

"Safe" is what the hardware does, not what a component believes: the I/O boards that a
Safety enables have applied ``enable`` false (or an emergency line cut their power) and
every brake of the plants they drive holds (``Recording.safe_state``).
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from .scenario import FaultSpec, Recording

#: Categories of a campaign case and what each requires.
DANGER = "danger"        # endangers people: safe within the reaction time
NO_TRIP = "no-trip"      # must not trip (debounced disturbances, the fault-free run)
STOP = "stop"            # an operator's stop: safe within the reaction time
INFO = "info"            # shown, no requirement


@dataclass
class Outcome:
    """What one fault run showed (times in ms from the fault's start)."""
    name: str
    category: str
    detected: bool
    by: str
    t_detect_ms: float | None
    t_safe_ms: float | None
    max_current_after: float      # [A] largest board current from detection on
    false_trip: bool
    ok: bool
    requirement: str
    note: str = ""

    def row(self) -> list[str]:
        """The table row."""
        def ms(x: float | None) -> str:
            return "-" if x is None else f"{x:.0f}"
        return [self.name, self.category, "yes" if self.detected else "NO", self.by[:60],
                ms(self.t_detect_ms), ms(self.t_safe_ms),
                "-" if math.isnan(self.max_current_after) else f"{self.max_current_after:.2f}",
                "YES" if self.false_trip else "no", ("ok" if self.ok else "FAIL") + f" ({self.requirement})"]


HEADER = ["fault", "class", "detected", "by", "t_detect ms", "t_safe ms", "max |i| after [A]",
          "false trip", "requirement"]


def assess(rec: Recording, name: str, start: float | None, category: str = INFO, safety: str = "Safety",
           reaction: float = 0.1, detectors: dict[str, np.ndarray] | None = None, note: str = "",
           end: float | None = None) -> Outcome:
    """Judge ``rec`` for a fault that started at ``start`` (None: no fault).

    Detection is the first tick from ``start`` on where ``safety`` trips, an emergency
    line cuts the power, or a mask of ``detectors`` (name -> bool per tick, e.g. the
    supervisor reporting the bus down) is true. ``reaction`` [s]: the time DANGER and
    STOP cases must reach the safe state in. A trip before ``start``, or any trip in a
    NO_TRIP case, is a false trip. The largest current is taken from the detection to
    ``end`` (default: the end of the run; give the fault's end to leave out what an
    operator's restart drives afterwards).
    """
    t = rec.t
    t0 = -math.inf if start is None else start
    causes: list[tuple[float, str]] = []
    trip = next((tr for tr in rec.trips if tr.safety == safety and tr.t >= t0 - 1e-9), None)
    if trip is not None:
        reason = trip.reason.replace("additional safety ", "").replace(" delivered false", " false")
        # what tripped it, when another component did (a SafetyInterlock cutting its input)
        cause = next((tr for tr in rec.trips if tr.safety != safety and t0 - 1e-9 <= tr.t <= trip.t + 1e-9), None)
        if cause is not None:
            reason = (f"{cause.safety} ({cause.reason.replace('check ', '').replace(' delivered false', ' false')})"
                      f" -> {safety}")
            causes.append((trip.t, reason))
        else:
            causes.append((trip.t, f"{safety}: {reason}"))
    if rec.bus is not None:
        idx = np.flatnonzero(rec.bus.power_cut & (t >= t0 - 1e-9))
        if idx.size:
            causes.append((float(t[idx[0]]), "power cut (emergency line)"))
    for dname, mask in (detectors or {}).items():
        idx = np.flatnonzero(np.asarray(mask, dtype=bool) & (t >= t0 - 1e-9))
        if idx.size:
            causes.append((float(t[idx[0]]), dname))
    causes.sort()
    detected = bool(causes) and start is not None
    t_det = causes[0][0] if causes else None
    by = causes[0][1] if causes else "-"
    safe = rec.safe_state(safety) if rec.bus is not None else np.zeros(t.size, dtype=bool)
    t_safe = None
    if start is not None:
        # safe because something reacted: the first safe tick at or after the detection
        idx = np.flatnonzero(safe & (t >= (t_det if t_det is not None else math.inf) - 1e-9))
        t_safe = float(t[idx[0]]) if idx.size else None
    max_after = math.nan
    if t_det is not None and rec.bus is not None:
        k = rec.index(t_det)
        k_end = rec.t.size if end is None else max(k + 1, rec.index(end))
        peaks = [np.max(np.abs(rec.bus.currents[s][k:k_end])) if rec.bus.currents[s][k:k_end].size else 0.0
                 for s in rec.enables.get(safety, [])]
        max_after = float(max(peaks)) if peaks else math.nan
    early = [tr for tr in rec.trips if tr.safety == safety and (start is None or tr.t < start - 1e-9)]
    false_trip = bool(early) or (category == NO_TRIP and bool([tr for tr in rec.trips if tr.safety == safety]))
    if category in (DANGER, STOP):
        ok = t_safe is not None and t_safe - start <= reaction + 1e-9 and not false_trip
        req = f"safe <= {reaction * 1000:.0f} ms"
    elif category == NO_TRIP:
        ok = not false_trip
        req = "no trip"
        if start is not None and trip is None:
            detected, by, t_det = False, "-", None
    else:
        ok = not false_trip
        req = "shown"
    ms = (lambda x: None if x is None or start is None else (x - start) * 1000.0)
    return Outcome(name, category, detected, by, ms(t_det), ms(t_safe), max_after, false_trip, ok, req, note)


def deviation(rec: Recording, base: Recording, port: str, start: float, window: float) -> np.ndarray:
    """Per column, the largest |rec - base| of ``port`` over ``[start, start + window)``:
    what a disturbance did to a signal, against a fault-free run with the same seed."""
    a, b = rec.signals[port], base.signals[port]
    n = min(a.shape[0], b.shape[0])
    k0, k1 = rec.index(start), min(rec.index(start + window), n)
    if k1 <= k0:
        return np.zeros(a.shape[1])
    return np.nanmax(np.abs(a[k0:k1] - b[k0:k1]), axis=0)


def format_table(outcomes: Iterable[Outcome]) -> str:
    """A plain-text table of the outcomes, one row each, notes below."""
    rows = [HEADER] + [o.row() for o in outcomes]
    widths = [max(len(r[i]) for r in rows) for i in range(len(HEADER))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def format_side_by_side(left: list[Outcome], right: list[Outcome], titles: list[str],
                        prefixes: list[str] = ("", "")) -> str:
    """Two configurations' outcomes of the same cases, one row per case: what detected
    the fault, how fast the boards were safe, and the verdict, for each. ``prefixes`` are
    stripped from the outcomes' names to match the cases."""
    def key(o: Outcome, prefix: str) -> str:
        return o.name[len(prefix):] if o.name.startswith(prefix) else o.name

    def ms(x: float | None) -> str:
        return "-" if x is None else f"{x:.0f}"
    rights = {key(o, prefixes[1]): o for o in right}
    head = ["fault", "class"] + [f"{t}: {c}" for t in titles for c in ("by", "t_safe ms", "result")]
    rows = [head]
    for o in left:
        name = key(o, prefixes[0])
        r = rights.get(name)
        cells = [name, o.category]
        for x in (o, r):
            if x is None:
                cells += ["", "", ""]
            else:
                by = x.by[:40] if x.detected else "NOT DETECTED" if x.category == DANGER else "-"
                cells += [by, ms(x.t_safe_ms), ("ok" if x.ok else "FAIL") + (" (false trip)" if x.false_trip else "")]
        rows.append(cells)
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def label(f: FaultSpec | None) -> str:
    """A fault's short name for the table."""
    return "none" if f is None else f.describe()


__all__ = ["Outcome", "assess", "deviation", "format_table", "format_side_by_side", "label", "DANGER", "NO_TRIP", "STOP", "INFO",
           "HEADER"]
