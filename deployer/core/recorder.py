"""Streaming CSV recording of port samples: the reporter behind ``--record``.

Rows go to the file as they come, in whole-row writes at least every PUSH_PERIOD, so a
one-hour run costs no memory. The columns come from the recorded ports' declared types
and sizes, so a port that writes late reads NaN until it does; only a port whose size
shows at its first write holds the header back, for a bounded number of rows. ``push`` is safe to call at any time: on a
failure, a safety trip or Ctrl-C the file holds everything up to the last completed
tick. Every open log is pushed to disk when the runtime logs an error (a component
failed, a safety tripped) and when the interpreter exits, so a process that dies after
a fault keeps the samples before it.
"""
from __future__ import annotations

import atexit
import csv
import io
import logging
import math
import time
import weakref
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np

from .errors import DeployerError
from .ports import InputPort, OutputPort, Port
from .types import flatten, is_sequence, lookup_type

_HOLD_LIMIT = 1000  # rows held back while waiting for a port's first sample
#: A row is handed to the OS once this long (wall seconds) has passed since the last
#: write: a process killed outright (SIGKILL) loses at most the rows of that time (and
#: the rows a Reporter holds while its header waits). Rows are written whole, so the
#: file ends with a complete row.
PUSH_PERIOD = 0.1
_CHUNK = 1 << 16   # bytes held before a write regardless of time

log = logging.getLogger("deployer")

_OPEN: weakref.WeakSet = weakref.WeakSet()   # every CsvLog not closed yet
_hooked = False


def flush_all() -> None:
    """Push the rows every open CSV log has written to disk (never raises). Rows a
    Reporter still holds for its header stay held: fixing the header early would drop the
    columns of ports whose size shows only at their first write."""
    for log in list(_OPEN):
        try:
            log.push()
        except Exception:  # a full disk must not turn an error report into a crash
            pass


class RecordError(DeployerError):
    """A record could not be written (a full disk): the run stops, the message says where."""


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
    """Write rows of (time, numbers) to CSV under a header of named columns.

    The log keeps its own buffer of whole rows and hands them to the OS in one write
    (unbuffered file), so a process killed outright leaves a file that ends with a
    complete row: a library buffer would spill a full block, cutting a row in two."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: IO[bytes] | None = open(self.path, "wb", buffering=0)
        self._held: list[str] = []      # whole rows not yet written
        self._held_bytes = 0
        self.columns: list[str] | None = None
        self.rows = 0
        self._pushed = time.monotonic()
        _OPEN.add(self)
        _hook()

    def set_columns(self, columns: list[str]) -> None:
        """Write the header (once, before the first row)."""
        if self.columns is None and self._file is not None:
            self.columns = list(columns)
            header = io.StringIO()
            csv.writer(header).writerow(["time", *self.columns])   # quotes a name that needs it
            self._hold(header.getvalue())
            self.push()

    def add_values(self, t: float, numbers: Any) -> None:
        """Append a row of numbers in column order."""
        if self._file is not None:
            # every field is a float's repr, which csv never quotes: one join writes the
            # bytes csv.writer would (its line ends in \r\n)
            self._hold(",".join([repr(t), *map(repr, map(float, numbers))]) + "\r\n")
            self.rows += 1
            if self._held_bytes >= _CHUNK or time.monotonic() - self._pushed >= PUSH_PERIOD:
                self.push()

    def _hold(self, text: str) -> None:
        self._held.append(text)
        self._held_bytes += len(text)

    def push(self) -> None:
        """Hand the rows written so far to the OS in one write (``flush_all`` calls it
        when an error is logged); a failed write stops the record with a RecordError."""
        self._pushed = time.monotonic()
        if self._file is None or not self._held:
            return
        data = "".join(self._held).encode()
        self._held, self._held_bytes = [], 0
        try:
            view = memoryview(data)
            while view:                         # a short write (a signal) continues
                view = view[self._file.write(view) or 0:]
        except OSError as exc:   # a full disk, a vanished mount: stop the record, say why
            f, self._file = self._file, None
            _OPEN.discard(self)
            try:
                f.close()
            except OSError:
                pass
            raise RecordError(f"writing the record {self.path} failed: {exc.strerror or exc} "
                              f"after {self.rows} rows") from None

    @property
    def closed(self) -> bool:
        """True once ``close`` ran."""
        return self._file is None

    def close(self) -> None:
        """Write what is held and close the file (idempotent)."""
        if self._file is not None:
            self.push()
            if self._file is not None:
                self._file.close()
                self._file = None
        _OPEN.discard(self)


def port_sample(port: Port) -> Any:
    """The latest sample seen on a port, without consuming anything."""
    if isinstance(port, InputPort):
        for ch in port.channels:
            if ch.output.last is not None:
                return ch.output.last
        return port.last
    return port.last  # type: ignore[attr-defined]


def declared_columns(port: Port) -> list[str] | None:
    """The CSV columns of a port from its declared type and size: one for a bool or a
    number, ``[i]`` per element of a sized vector, one per field of a message whose
    fields all have a fixed size; None when a size is known only at the first write (an
    unsized vector, a message with a list such as AnalogMsg.values)."""
    name = port.full_name
    info = lookup_type(port.type)
    if info.name == "doubles":
        n = port.size
        return None if n is None else [f"{name}[{i}]" for i in range(n)]
    example = info.default()
    if _has_sequence(example):
        return None
    return [c for c, _ in flatten(name, example)]


def _has_sequence(value: Any) -> bool:
    if is_sequence(value):
        return True
    if is_dataclass(value):
        return any(_has_sequence(getattr(value, f.name)) for f in fields(value))
    return False


class Reporter:
    """Sample a set of ports every ``every`` ticks into a CSV log (columns ``Comp.port[i]``).

    The columns come from the declared types and sizes (``declared_columns``): a port
    reads NaN until it writes, so a port that writes late (a Safety whose part starts
    later) still has its columns. Where a size is known only at the first write, rows are
    held until every such port wrote, for at most ``hold`` rows; a port that has not
    written by then is named in a warning as not recorded. No requested port is dropped
    without a message, and a sample larger than its columns is said once.
    """

    def __init__(self, path: str | Path | Any, ports: list[Port], every: int = 1, hold: int = _HOLD_LIMIT) -> None:
        # a path is a CSV file; anything with set_columns, add_values and close (RowBuffer) a sink
        self.log = CsvLog(path) if isinstance(path, (str, Path)) else path
        self.ports = ports
        self.every = max(1, every)
        self.hold = hold
        self._count = 0
        self._columns: list[list[str] | None] = [declared_columns(p) for p in ports]
        self._held: list[tuple[float, list[Any]]] = []
        self._fixed = False
        self._said: set[str] = set()
        #: Ports named as not recorded (no columns: they had not written within ``hold`` rows).
        self.not_recorded: list[str] = []

    def tick_ports(self) -> list[OutputPort]:
        """The output ports ``sample`` reads (an input port's: its writers'): a compiled
        schedule writes them every tick (deployer/core/segments.py)."""
        out: list[OutputPort] = []
        for port in self.ports:
            if isinstance(port, InputPort):
                out += [ch.output for ch in port.channels]
            else:
                out.append(port)  # type: ignore[arg-type]
        return out

    def sample(self, t: float) -> None:
        """Engine tick hook: record one row every ``every`` ticks."""
        self._count += 1
        if (self._count - 1) % self.every:
            return
        samples = [port_sample(p) for p in self.ports]
        if not self._fixed:
            for i, s in enumerate(samples):
                if self._columns[i] is None and s is not None:
                    self._columns[i] = [c for c, _ in flatten(self.ports[i].full_name, s)]
            self._held.append((t, samples))
            if all(c is not None for c in self._columns) or len(self._held) >= self.hold:
                self._fix()
            return
        self._write(t, samples)

    @property
    def _where(self) -> str:
        """The record's file, for messages (a log in memory has none)."""
        return str(getattr(self.log, "path", "the record"))

    def _fix(self) -> None:
        missing = [p.full_name for p, c in zip(self.ports, self._columns) if c is None]
        if missing:
            self.not_recorded = missing
            log.warning("not recorded in %s: %s: the size of each is known only when it writes, "
                        "and none had written after %d rows", self._where,
                        ", ".join(missing), len(self._held))
        empty = [p.full_name for p, c in zip(self.ports, self._columns) if c == []]
        if empty:
            self.not_recorded += empty
            log.warning("not recorded in %s: %s: a vector of 0 elements (its declared size, or "
                        "the size of its first write) has no columns", self._where, ", ".join(empty))
        self.log.set_columns([c for cols in self._columns if cols for c in cols])
        self._fixed = True
        held, self._held = self._held, []
        for t, samples in held:
            self._write(t, samples)

    def _write(self, t: float, samples: list[Any]) -> None:
        row: list[float] = []
        for port, cols, s in zip(self.ports, self._columns, samples):
            if not cols:
                continue
            if s is None:
                row += [math.nan] * len(cols)
                continue
            if type(s) is np.ndarray and s.dtype.kind == "f" and s.ndim == 1:
                values = s.tolist()       # the common sample, without building column names
            elif type(s) is float:
                values = [s]
            else:
                values = [v for _, v in flatten(port.full_name, s)]
            if len(values) != len(cols):
                self._mismatch(port, len(values), len(cols))
                values = (values + [math.nan] * len(cols))[:len(cols)]
            row += values
        self.log.add_values(t, row)

    def _mismatch(self, port: Port, got: int, n: int) -> None:
        if port.full_name not in self._said:
            self._said.add(port.full_name)
            log.warning("recording %s: a sample of %d values where its %d columns are (%s): "
                        "the columns stay, %s", port.full_name, got, n, self._where,
                        "extra values are not recorded" if got > n else "the missing ones are NaN")

    def close(self) -> None:
        """Fix the header if still waiting (naming what is not recorded), flush and close."""
        if not self._fixed:
            self._fix()
        self.log.close()


class RowBuffer:
    """A Reporter's sink in memory: the columns and rows of a run (``Session.run(record=...)``)."""

    def __init__(self) -> None:
        self.columns: list[str] | None = None
        self.times: list[float] = []
        self.rows: list[list[float]] = []

    def set_columns(self, columns: list[str]) -> None:
        """The header (``Comp.port[i]``, as the CSV recorder names them)."""
        self.columns = list(columns)

    def add_values(self, t: float, numbers: Any) -> None:
        """One row."""
        self.times.append(t)
        self.rows.append(list(numbers))

    def close(self) -> None:
        """Nothing to release."""
