"""Traces: CSV files with a header (``time`` plus named columns), as ``Signal::Tracing``
and the deployer's ``--record`` write them.

A column is named after the output port that fed it, element index in brackets
(``Controller.jointErrors[0]``). Selections name columns exactly, or name a port
without an index to take all its elements in order (``Controller.jointErrors``).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import AnalysisError


@dataclass
class Trace:
    """One CSV file: its column names and a (samples x columns) float array."""
    path: str
    columns: list[str]
    data: np.ndarray

    def column(self, name: str) -> np.ndarray:
        """The samples of column ``name``."""
        return self.data[:, self.columns.index(name)]

    def has_time(self) -> bool:
        """Whether the trace has a ``time`` column."""
        return "time" in self.columns


def read_trace(path: str | Path) -> Trace:
    """Read a CSV trace; raise AnalysisError with the file name on anything malformed."""
    p = Path(path)
    try:
        with open(p, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except OSError as exc:
        raise AnalysisError(f"{p}: cannot read the trace: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise AnalysisError(f"{p}: not a text (CSV) file") from None
    if not rows:
        raise AnalysisError(f"{p}: the trace is empty (expected a header line and samples)")
    header = [h.strip() for h in rows[0]]
    if any(_is_number(h) for h in header):
        raise AnalysisError(f"{p}: the first line must be a header of column names, got {rows[0][:4]}...")
    body = [r for r in rows[1:] if r]
    if not body:
        raise AnalysisError(f"{p}: the trace has a header but no samples")
    data = np.empty((len(body), len(header)))
    for i, r in enumerate(body):
        if len(r) != len(header):
            raise AnalysisError(f"{p}: line {i + 2} has {len(r)} values, the header has {len(header)}")
        try:
            data[i] = [float(v) for v in r]
        except ValueError:
            bad = next(v for v in r if not _is_number(v))
            raise AnalysisError(f"{p}: line {i + 2}: {bad!r} is not a number") from None
    return Trace(str(p), header, data)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _base(name: str) -> str:
    return name.split("[", 1)[0]


def select(trace: Trace, spec: str | list[str], what: str) -> list[str]:
    """The column names a selection means: comma-separated names, each an exact column
    or a port name standing for all its ``[i]`` elements. ``what`` names the option in
    errors (``--d``)."""
    items = spec if isinstance(spec, list) else [s.strip() for s in spec.split(",")]
    items = [s for s in items if s]
    if not items:
        raise AnalysisError(f"{what}: no columns given")
    chosen: list[str] = []
    for item in items:
        if item in trace.columns:
            chosen.append(item)
            continue
        elements = [c for c in trace.columns if "[" in c and _base(c) == item]
        if not elements:
            raise AnalysisError(f"{what}: {trace.path} has no column {item!r}{_suggest(item, trace.columns)}")
        chosen.extend(elements)
    return chosen


def _suggest(name: str, columns: list[str]) -> str:
    import difflib
    ports = list(dict.fromkeys([_base(c) for c in columns] + columns))
    close = difflib.get_close_matches(name, ports, n=3, cutoff=0.5)
    if close:
        return f" (did you mean {', '.join(close)}?)"
    return f"; its columns are {', '.join(list(dict.fromkeys(_base(c) for c in columns)))}"


def sample_rate(trace: Trace, fs: float | None) -> float:
    """The sampling rate [Hz]: ``fs`` if given, else from the ``time`` column, which must
    then be uniformly spaced (within 1 %)."""
    if fs is not None:
        if not (math.isfinite(fs) and fs > 0):
            raise AnalysisError(f"--fs must be a positive frequency in Hz, got {fs}")
        return fs
    if not trace.has_time():
        raise AnalysisError(f"{trace.path}: no 'time' column; give the sampling rate with --fs HZ")
    t = trace.column("time")
    dt = np.diff(t)
    if dt.size == 0:
        raise AnalysisError(f"{trace.path}: a single sample, no sampling rate")
    step = float(np.median(dt))
    if not step > 0 or np.max(np.abs(dt - step)) > 0.01 * step:
        raise AnalysisError(f"{trace.path}: the time column is not uniformly spaced (steps "
                            f"{dt.min():g} to {dt.max():g} s); give the sampling rate with --fs HZ")
    return 1.0 / step


def window(trace: Trace, fs: float, start: float = 0.0, end: float | None = None) -> Trace:
    """The samples from ``start`` to ``end`` seconds (from the time column, else counted
    from the first sample at ``fs``)."""
    n = trace.data.shape[0]
    t = trace.column("time") - trace.column("time")[0] if trace.has_time() else np.arange(n) / fs
    keep = t >= start - 0.5 / fs
    if end is not None:
        keep &= t < end - 0.5 / fs
    if not keep.any():
        raise AnalysisError(f"{trace.path}: no samples between {start} s and {end} s "
                            f"(the trace covers {t[-1]:.3f} s)")
    return Trace(trace.path, trace.columns, trace.data[keep])


def signals(trace: Trace, names: list[str]) -> np.ndarray:
    """The columns ``names`` as a (columns x samples) array; non-finite values are an error
    (leading incomplete rows, which a recorder pads with NaN, are dropped first)."""
    x = np.stack([trace.column(n) for n in names])
    finite = np.isfinite(x).all(axis=0)
    first = int(np.argmax(finite)) if finite.any() else x.shape[1]
    x = x[:, first:]
    if x.shape[1] == 0:
        raise AnalysisError(f"{trace.path}: columns {', '.join(names)} hold no complete sample")
    bad = ~np.isfinite(x)
    if bad.any():
        row, col = np.argwhere(bad.T)[0]
        raise AnalysisError(f"{trace.path}: column {names[col]} has {int(bad.sum())} non-finite "
                            f"value(s), the first at sample {first + row}")
    return x
