"""Read an axis log (CSV with a header row, analysis.traces.read_table) into arrays, mapping
logical names to columns."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from analysis.errors import InputError
from analysis.traces import read_table

#: Logical signal names of an axis log and what they mean.
LOGICAL_NAMES: dict[str, str] = {
    "t": "time [s]",
    "q": "position",
    "qd": "velocity",
    "u": "actuator effort",
    "r": "reference",
}


@dataclass(frozen=True)
class AxisData:
    """One axis log: time, effort and at least one of position and velocity."""

    t: np.ndarray
    u: np.ndarray
    q: np.ndarray | None = None
    qd: np.ndarray | None = None
    r: np.ndarray | None = None
    name: str = "data"


#: What the effort column is: how much it leads the logged motion (see hold_of).
EFFORT_KINDS = {
    "command": "a command, held until the next sample (a zero-order hold): it acts, on "
               "average, half a sample after it is logged",
    "measured": "a measurement sampled with the motion (a current or force sensor)",
}


def hold_of(data: AxisData, effort: str) -> float:
    """[s] How much the logged effort leads the logged motion: half the median sample
    period for a held ``command``, 0 for a ``measured`` effort."""
    if effort not in EFFORT_KINDS:
        raise InputError(f"--effort: {effort!r} is not one of {', '.join(EFFORT_KINDS)}")
    if effort == "measured":
        return 0.0
    steps = np.diff(data.t)
    steps = steps[steps > 0]
    return 0.5 * float(np.median(steps)) if steps.size else 0.0


def parse_columns(spec: str | None) -> dict[str, str]:
    """Parse ``t=time,q=pos,u=force`` into {logical name: CSV header name}."""
    mapping = {name: name for name in LOGICAL_NAMES}
    if not spec:
        return mapping
    for item in spec.split(","):
        key, sep, value = item.partition("=")
        key, value = key.strip(), value.strip()
        if not sep or not value:
            raise InputError(f"--columns: expected NAME=HEADER, got {item.strip()!r}")
        if key not in LOGICAL_NAMES:
            known = ", ".join(LOGICAL_NAMES)
            raise InputError(f"--columns: unknown logical name {key!r} (known: {known})")
        mapping[key] = value
    return mapping


def read_axis_csv(path: str | Path, columns: Mapping[str, str] | None = None) -> AxisData:
    """Read and check an axis log; raise InputError with a one-line reason if unusable."""
    path = Path(path)
    mapping = dict(columns) if columns else parse_columns(None)
    table = read_table(path, set(mapping.values()))
    header = table.columns
    every = ", ".join(table.file_columns)
    index: dict[str, int] = {}
    for key, name in mapping.items():
        if name in header:
            index[key] = header.index(name)
    for key in ("t", "u"):
        if key not in index:
            raise InputError(
                f"{path}: no column {mapping[key]!r} for {key} ({LOGICAL_NAMES[key]}); "
                f"columns are: {every}"
            )
    if "q" not in index and "qd" not in index:
        raise InputError(
            f"{path}: needs a position column {mapping['q']!r} (q) or a velocity column "
            f"{mapping['qd']!r} (qd); columns are: {every}"
        )
    arrays = {key: table.data[:, col] for key, col in index.items()}
    for key, col in index.items():
        bad = ~np.isfinite(arrays[key])
        if bad.any():
            row = int(np.argmax(bad))
            raise InputError(f"{path}: line {table.line(row)}: column {header[col]!r} ({key}) is not "
                             f"a finite number ({_cell_text(arrays[key][row])})")
    t = arrays["t"]
    if t.size < 2:
        raise InputError(f"{path}: fewer than two data rows")
    steps = np.diff(t)
    if np.any(steps <= 0):
        bad = int(np.argmax(steps <= 0))
        raise InputError(
            f"{path}: line {table.line(bad + 1)}: time column {mapping['t']!r} is not increasing "
            f"({t[bad]:g} -> {t[bad + 1]:g})"
        )
    return AxisData(t=t, u=arrays["u"], q=arrays.get("q"), qd=arrays.get("qd"), r=arrays.get("r"),
                    name=path.name)


def _cell_text(value: float) -> str:
    # the reader keeps an empty cell as NaN
    return "empty or nan" if math.isnan(value) else repr(float(value))


def write_axis_csv(path: str | Path, columns: Mapping[str, np.ndarray]) -> None:
    """Write equally long arrays as a CSV with the mapping's keys as header."""
    names = list(columns)
    table = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    header = ",".join(names)
    np.savetxt(path, table, delimiter=",", header=header, comments="", fmt="%.10g")
