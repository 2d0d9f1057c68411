"""Read an axis log (CSV with a header row) into arrays, mapping logical names to columns."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from validate.errors import DiagnoseError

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


def parse_columns(spec: str | None) -> dict[str, str]:
    """Parse ``t=time,q=pos,u=force`` into {logical name: CSV header name}."""
    mapping = {name: name for name in LOGICAL_NAMES}
    if not spec:
        return mapping
    for item in spec.split(","):
        key, sep, value = item.partition("=")
        key, value = key.strip(), value.strip()
        if not sep or not value:
            raise DiagnoseError(f"--columns: expected NAME=HEADER, got {item.strip()!r}")
        if key not in LOGICAL_NAMES:
            known = ", ".join(LOGICAL_NAMES)
            raise DiagnoseError(f"--columns: unknown logical name {key!r} (known: {known})")
        mapping[key] = value
    return mapping


def _delimiter(header: str) -> str:
    # Logs come from many tools (EPOS exports use ';'); the header row decides.
    return max([",", ";", "\t"], key=header.count)


def read_axis_csv(path: str | Path, columns: Mapping[str, str] | None = None) -> AxisData:
    """Read and check an axis log; raise DiagnoseError with a one-line reason if unusable."""
    path = Path(path)
    mapping = dict(columns) if columns else parse_columns(None)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise DiagnoseError(f"{path}: cannot read: {getattr(exc, 'strerror', None) or exc}") from None
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise DiagnoseError(f"{path}: empty file or no header row")
    rows = list(csv.reader(lines, delimiter=_delimiter(lines[0])))
    header = [h.strip() for h in rows[0]]
    index: dict[str, int] = {}
    for key, name in mapping.items():
        if name in header:
            index[key] = header.index(name)
    for key in ("t", "u"):
        if key not in index:
            raise DiagnoseError(
                f"{path}: no column {mapping[key]!r} for {key} ({LOGICAL_NAMES[key]}); "
                f"columns are: {', '.join(header)}"
            )
    if "q" not in index and "qd" not in index:
        raise DiagnoseError(
            f"{path}: needs a position column {mapping['q']!r} (q) or a velocity column "
            f"{mapping['qd']!r} (qd); columns are: {', '.join(header)}"
        )
    values: dict[str, list[float]] = {key: [] for key in index}
    line_nos: list[int] = []
    for line_no, row in enumerate(rows[1:], start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        for key, col in index.items():
            cell = row[col].strip() if col < len(row) else ""
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise DiagnoseError(
                    f"{path}: line {line_no}: column {header[col]!r} ({key}) is not a finite number: {cell!r}"
                )
            values[key].append(value)
        line_nos.append(line_no)
    arrays = {key: np.asarray(v, dtype=float) for key, v in values.items()}
    t = arrays["t"]
    if t.size < 2:
        raise DiagnoseError(f"{path}: fewer than two data rows")
    steps = np.diff(t)
    if np.any(steps <= 0):
        bad = int(np.argmax(steps <= 0))
        raise DiagnoseError(
            f"{path}: line {line_nos[bad + 1]}: time column {mapping['t']!r} is not increasing "
            f"({t[bad]:g} -> {t[bad + 1]:g})"
        )
    return AxisData(
        t=t,
        u=arrays["u"],
        q=arrays.get("q"),
        qd=arrays.get("qd"),
        r=arrays.get("r"),
        name=path.name,
    )


def write_axis_csv(path: str | Path, columns: Mapping[str, np.ndarray]) -> None:
    """Write equally long arrays as a CSV with the mapping's keys as header."""
    names = list(columns)
    table = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    header = ",".join(names)
    np.savetxt(path, table, delimiter=",", header=header, comments="", fmt="%.10g")
