"""Traces: CSV files with a header row (``time`` plus named columns), as ``Signal::Tracing``
and the deployer's ``--record`` write them, and any log with a header row and numbers.

``read_table`` is the one CSV reader of ``analyze`` and ``diagnose``: the header row
decides the delimiter (``,``, ``;`` or a tab), blank lines are skipped, ``nan`` and empty
cells are NaN (the caller decides what a missing value means), anything else that is
not a number is an error naming its line and column. The numbers are parsed by numpy
(``loadtxt``, on the chosen columns only); only a file it refuses is read again line by
line, to say where it is malformed or to keep its empty cells (benchmarks/csv_reader.py
measures both).

A column is named after the output port that fed it, element index in brackets
(``Controller.jointErrors[0]``). Selections name columns exactly, or name a port
without an index to take all its elements in order (``Controller.jointErrors``).
"""
from __future__ import annotations

import csv
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Collection

import numpy as np

from .errors import InputError

DELIMITERS = (",", ";", "\t")


@dataclass
class Trace:
    """One CSV file: its column names, a (samples x columns) float array and, per row,
    the line of the file it came from (for messages); ``file_columns`` are all the file's
    columns when only some were read."""
    path: str
    columns: list[str]
    data: np.ndarray
    lines: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    file_columns: list[str] = field(default_factory=list)

    def column(self, name: str) -> np.ndarray:
        """The samples of column ``name``."""
        return self.data[:, self.columns.index(name)]

    def has_time(self) -> bool:
        """Whether the trace has a ``time`` column."""
        return "time" in self.columns

    def line(self, row: int) -> int:
        """The file line of data row ``row`` (0-based)."""
        return int(self.lines[row]) if self.lines.size else row + 2


def delimiter(header: str) -> str:
    """The delimiter a header row uses: the most frequent of ``,``, ``;`` and tab."""
    # Logs come from many tools (EPOS exports use ';'); the header row decides.
    return max(DELIMITERS, key=header.count)


def read_table(path: str | Path,
               columns: Collection[str] | Callable[[str], bool] | None = None) -> Trace:
    """Read a CSV file with a header row of names; raise InputError naming the file and,
    for malformed data, the line. ``columns`` (names, or a test of a name) keeps only
    those columns, and parses only them: much faster on a wide log."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise InputError(f"{p}: cannot read the file: {exc.strerror or exc}") from None
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    first = len(raw) - len(raw.lstrip(b"\r\n \t"))   # leading blank lines
    end = raw.find(b"\n", first)
    try:
        header_line = (raw[first:] if end < 0 else raw[first:end]).decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(f"{p}: cannot read the file: not a text (CSV) file") from None
    if not header_line.strip():
        raise InputError(f"{p}: empty file or no header row")
    delim = delimiter(header_line)
    header = [h.strip() for h in next(csv.reader([header_line], delimiter=delim))]
    while len(header) > 1 and not header[-1]:
        header.pop()        # trailing delimiters
    if any(_is_number(h) for h in header if h):
        raise InputError(f"{p}: the first line must be a header of column names, got "
                         f"{header[:4]}...")
    header_no = raw.count(b"\n", 0, first) + 1
    keep = _chosen(header, columns)
    body = b"" if end < 0 else raw[end + 1:]
    data = _fast(p, body, delim, len(header), header_no, keep)
    if data is not None:
        lines = _line_numbers(body, header_no) if b"\n\n" in body.replace(b"\r", b"") else \
            np.arange(data.shape[0]) + header_no + 1
        return Trace(str(p), [header[k] for k in keep], data, lines, header)
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(f"{p}: cannot read the file: not a text (CSV) file") from None
    data, lines = _careful(p, text, delim, header, header_no, keep)
    return Trace(str(p), [header[k] for k in keep], data, lines, header)


def _chosen(header: list[str], columns: Collection[str] | Callable[[str], bool] | None) -> list[int]:
    if columns is None:
        return list(range(len(header)))
    test = columns if callable(columns) else set(columns).__contains__
    return [k for k, name in enumerate(header) if test(name)]


def _fast(p: Path, body: bytes, delim: str, width: int, header_no: int, keep: list[int]
          ) -> np.ndarray | None:
    """numpy's parser on the file itself; None when it refuses (a bad cell, an empty cell,
    a ragged row, a line of blanks)."""
    if not body.strip():
        return np.empty((0, len(keep)))
    if not keep:
        return None         # nothing to parse: the careful path still checks the rows
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")      # numpy's "input contained no data"
            data = np.loadtxt(p, delimiter=delim, dtype=float, ndmin=2, comments=None,
                              skiprows=header_no, usecols=keep if len(keep) < width else None,
                              encoding="utf-8-sig")
    except (ValueError, UnicodeDecodeError):
        return None
    if data.shape[1] != len(keep):
        return None
    if len(keep) < width and not _rectangular(body, delim, width):
        return None         # numpy checks only the columns it parses
    return data


def _rectangular(body: bytes, delim: str, width: int) -> bool:
    """Every non-blank line has ``width - 1`` delimiters (counted by numpy, not per line)."""
    buf = np.frombuffer(body, dtype=np.uint8)
    ends = np.flatnonzero(buf == 10)
    if buf.size and buf[-1] != 10:
        ends = np.append(ends, buf.size)
    starts = np.concatenate([[0], ends[:-1] + 1])
    marks = np.flatnonzero(buf == ord(delim))
    per_line = np.searchsorted(marks, ends) - np.searchsorted(marks, starts)
    content = np.flatnonzero((buf != 10) & (buf != 13))     # blank: no character but line ends
    blank = np.searchsorted(content, ends) == np.searchsorted(content, starts)
    return bool(np.all(per_line[~blank] == width - 1))


def _line_numbers(body: bytes, header_no: int) -> np.ndarray:
    """File line of every non-blank line of ``body`` (numpy skips blank lines)."""
    buf = np.frombuffer(body.replace(b"\r", b""), dtype=np.uint8)
    ends = np.flatnonzero(buf == 10)
    if buf.size and buf[-1] != 10:
        ends = np.append(ends, buf.size)
    starts = np.concatenate([[0], ends[:-1] + 1])
    return np.flatnonzero(ends > starts) + header_no + 1


def _careful(p: Path, body: str, delim: str, header: list[str], header_no: int, keep: list[int]
             ) -> tuple[np.ndarray, np.ndarray]:
    """Row by row: ragged rows and cells that are not numbers (in the kept columns) are
    errors naming the line, empty cells NaN."""
    width = len(header)
    rows: list[list[float]] = []
    lines: list[int] = []
    for offset, row in enumerate(csv.reader(body.splitlines(), delimiter=delim)):
        line_no = header_no + 1 + offset
        if not row or all(not cell.strip() for cell in row):
            continue
        while len(row) > width and not row[-1].strip():
            row = row[:-1]      # trailing delimiters
        if len(row) != width:
            raise InputError(f"{p}: line {line_no} has {len(row)} values, the header has {width}")
        values = []
        for k in keep:
            name, cell = header[k], row[k].strip()
            if not cell:
                values.append(math.nan)
                continue
            try:
                values.append(float(cell))
            except ValueError:
                raise InputError(f"{p}: line {line_no}: column {name!r} is not a number: "
                                 f"{cell!r}") from None
        rows.append(values)
        lines.append(line_no)
    data = np.array(rows, dtype=float).reshape(len(rows), len(keep))
    return data, np.array(lines, dtype=int)


def read_trace(path: str | Path) -> Trace:
    """Read a CSV trace (``read_table``) that has samples."""
    trace = read_table(path)
    if not trace.columns or trace.data.shape[0] == 0:
        raise InputError(f"{trace.path}: the trace has a header but no samples")
    return trace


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
        raise InputError(f"{what}: no columns given")
    chosen: list[str] = []
    for item in items:
        if item in trace.columns:
            chosen.append(item)
            continue
        elements = [c for c in trace.columns if "[" in c and _base(c) == item]
        if not elements:
            raise InputError(f"{what}: {trace.path} has no column {item!r}{_suggest(item, trace.columns)}")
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
            raise InputError(f"--fs must be a positive frequency in Hz, got {fs}")
        return fs
    if not trace.has_time():
        raise InputError(f"{trace.path}: no 'time' column; give the sampling rate with --fs HZ")
    t = trace.column("time")
    dt = np.diff(t)
    if dt.size == 0:
        raise InputError(f"{trace.path}: a single sample, no sampling rate")
    step = float(np.median(dt))
    if not step > 0 or np.max(np.abs(dt - step)) > 0.01 * step:
        raise InputError(f"{trace.path}: the time column is not uniformly spaced (steps "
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
        raise InputError(f"{trace.path}: no samples between {start} s and {end} s "
                            f"(the trace covers {t[-1]:.3f} s)")
    return Trace(trace.path, trace.columns, trace.data[keep],
                 trace.lines[keep] if trace.lines.size else trace.lines)


def signals(trace: Trace, names: list[str]) -> np.ndarray:
    """The columns ``names`` as a (columns x samples) array; non-finite values are an error
    (leading incomplete rows, which a recorder pads with NaN, are dropped first)."""
    x = np.stack([trace.column(n) for n in names])
    finite = np.isfinite(x).all(axis=0)
    first = int(np.argmax(finite)) if finite.any() else x.shape[1]
    x = x[:, first:]
    if x.shape[1] == 0:
        raise InputError(f"{trace.path}: columns {', '.join(names)} hold no complete sample")
    bad = ~np.isfinite(x)
    if bad.any():
        row, col = np.argwhere(bad.T)[0]
        raise InputError(f"{trace.path}: column {names[col]} has {int(bad.sum())} non-finite "
                            f"value(s), the first at sample {first + row}")
    return x
