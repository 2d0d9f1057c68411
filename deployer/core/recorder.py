"""Streaming CSV recording of port samples: the reporter behind ``--record``.

Rows go straight to a buffered file, so a one-hour run costs no memory; the header is
fixed once every recorded port has produced a sample (rows before that are held and
padded with NaN). ``flush`` is safe to call at any time: on a failure, a safety trip
or Ctrl-C the file holds everything up to the last completed tick. Every open log is
pushed to disk when the runtime logs an error (a component failed, a safety tripped)
and when the interpreter exits, so a process that dies after a fault keeps the samples
before it.
"""
from __future__ import annotations

import atexit
import csv
import logging
import math
import weakref
from pathlib import Path
from typing import IO, Any

from .ports import InputPort, Port
from .types import flatten

_HOLD_LIMIT = 1000  # rows held back while waiting for a port's first sample

_OPEN: weakref.WeakSet = weakref.WeakSet()   # every CsvLog not closed yet
_hooked = False


def flush_all() -> None:
    """Push the rows every open CSV log has written to disk (never raises). Rows still
    held for a header are left held: fixing the header early would drop the columns of
    ports that have not delivered yet."""
    for log in list(_OPEN):
        try:
            log.push()
        except Exception:  # a full disk must not turn an error report into a crash
            pass


class _FlushOnError(logging.Filter):
    """On the "deployer" logger: an error record flushes the open logs first. A filter,
    not a handler, so the logging setup (and Python's last-resort output) is unchanged."""

    def filter(self, record: logging.LogRecord) -> bool:
        if record.levelno >= logging.ERROR:
            flush_all()
        return True


def _hook() -> None:
    global _hooked
    if not _hooked:
        _hooked = True
        logging.getLogger("deployer").addFilter(_FlushOnError())
        atexit.register(flush_all)


class CsvLog:
    """Write rows of (time, named numbers) to CSV with a header fixed from the data."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: IO[str] | None = open(self.path, "w", newline="", buffering=1 << 16)
        self._writer = csv.writer(self._file)
        self.columns: list[str] | None = None
        self._held: list[tuple[float, dict[str, float]]] = []
        self.rows = 0
        _OPEN.add(self)
        _hook()

    def add(self, t: float, values: list[tuple[str, float]], complete: bool = True) -> None:
        """Append one row; ``complete`` says every source has produced a sample."""
        if self._file is None:
            return
        if self.columns is None:
            self._held.append((t, dict(values)))
            if complete or len(self._held) >= _HOLD_LIMIT:
                self._fix_header()
            return
        row = dict(values)
        self._write(t, row)

    def add_values(self, t: float, numbers: Any) -> None:
        """Append a row of numbers in column order (the fast path, once the header is fixed)."""
        if self._file is not None:
            # every field is a float's repr, which csv never quotes: one join writes the
            # bytes csv.writer would (its line ends in \r\n)
            self._file.write(",".join([repr(t), *map(repr, map(float, numbers))]) + "\r\n")
            self.rows += 1

    def _fix_header(self) -> None:
        cols: dict[str, None] = {}
        for _, row in self._held:
            cols.update(dict.fromkeys(row))
        self.columns = list(cols)
        self._writer.writerow(["time", *self.columns])
        for t, row in self._held:
            self._write(t, row)
        self._held.clear()

    def _write(self, t: float, row: dict[str, float]) -> None:
        self._writer.writerow([repr(t), *(_fmt(row.get(c, math.nan)) for c in self.columns)])
        self.rows += 1

    def flush(self) -> None:
        """Write held rows and push the buffer to disk."""
        if self._file is None:
            return
        if self.columns is None and self._held:
            self._fix_header()
        self._file.flush()

    @property
    def closed(self) -> bool:
        """True once ``close`` ran."""
        return self._file is None

    def push(self) -> None:
        """Push the written rows to disk (held rows stay held)."""
        if self._file is not None:
            self._file.flush()

    def close(self) -> None:
        """Flush and close the file (idempotent)."""
        if self._file is not None:
            self.flush()
            self._file.close()
            self._file = None
        _OPEN.discard(self)


def _fmt(v: float) -> str:
    return repr(float(v))


def port_sample(port: Port) -> Any:
    """The latest sample seen on a port, without consuming anything."""
    if isinstance(port, InputPort):
        for ch in port.channels:
            if ch.output.last is not None:
                return ch.output.last
        return port.last
    return port.last  # type: ignore[attr-defined]


class Reporter:
    """Sample a set of ports every ``every`` ticks into a CSV log (columns ``Comp.port[i]``)."""

    def __init__(self, path: str | Path, ports: list[Port], every: int = 1) -> None:
        self.log = CsvLog(path)
        self.ports = ports
        self.every = max(1, every)
        self._count = 0

    def sample(self, t: float) -> None:
        """Engine tick hook: record one row every ``every`` ticks."""
        self._count += 1
        if (self._count - 1) % self.every:
            return
        values: list[tuple[str, float]] = []
        complete = True
        for p in self.ports:
            s = port_sample(p)
            if s is None and p.type == "doubles" and p.size:
                # the columns are known from the declared size: no need to hold rows back
                values.extend((f"{p.full_name}[{i}]", math.nan) for i in range(p.size))
            elif s is None:
                complete = False
            else:
                values.extend(flatten(p.full_name, s))
        self.log.add(t, values, complete)

    def close(self) -> None:
        """Flush and close."""
        self.log.close()
