"""Speed of the one CSV reader (analysis.traces.read_table) against row-by-row parsing.

    python benchmarks/csv_reader.py [--rows N] [--columns M] [--repeat R]

Writes a log like ``deployer --record`` does (a ``time`` column and M recorded
numbers at full precision, N rows), then reads it, best of R, with

- ``read_table``: numpy's parser (the path every well-formed file takes);
- ``read_table`` of three columns (what ``diagnose axis`` reads of a wide log): numpy
  parses only those;
- ``read_table``, careful path: the same file with one empty cell, which numpy
  refuses, so the file is parsed again row by row to keep the cell as NaN;
- the baseline: ``csv.reader`` and ``float()`` per cell into an array, the way
  analyze's and diagnose's three readers parsed before they became one.

The figures are ratios against the baseline in the same process (the machine is
shared; absolute times vary).
"""

from __future__ import annotations

import argparse
import csv
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analysis.traces import read_table  # noqa: E402


def baseline(path: Path) -> np.ndarray:
    """Row-by-row parsing: csv.reader, float() per cell."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    body = [r for r in rows[1:] if r]
    data = np.empty((len(body), len(rows[0])))
    for i, r in enumerate(body):
        data[i] = [float(v) for v in r]
    return data


def write_log(path: Path, rows: int, columns: int, hole: bool = False) -> None:
    """A recorder-like log; ``hole`` leaves one cell empty."""
    rng = np.random.default_rng(0)
    t = np.arange(rows) * 1e-3
    values = np.cumsum(rng.normal(0.0, 1e-3, (rows, columns)), axis=0)
    header = ["time"] + [f"Comp{j // 4}.out[{j % 4}]" for j in range(columns)]
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        for i in range(rows):
            cells = [repr(float(t[i]))] + [repr(float(v)) for v in values[i]]
            if hole and i == rows // 2:
                cells[1] = ""
            writer.writerow(cells)


def best(fn, path: Path, repeat: int) -> float:
    """The shortest of ``repeat`` wall times of ``fn(path)``."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn(path)
        times.append(time.perf_counter() - start)
    return min(times)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the table; return 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=60_000)
    parser.add_argument("--columns", type=int, default=30)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        clean, holed = Path(tmp) / "log.csv", Path(tmp) / "hole.csv"
        write_log(clean, args.rows, args.columns)
        write_log(holed, args.rows, args.columns, hole=True)
        size = clean.stat().st_size / 1e6
        fast = read_table(clean).data
        np.testing.assert_allclose(fast, baseline(clean), rtol=1e-15)   # the same numbers
        assert np.isnan(read_table(holed).data[args.rows // 2, 1])
        t_base = best(baseline, clean, args.repeat)
        t_fast = best(read_table, clean, args.repeat)
        t_careful = best(read_table, holed, args.repeat)
        three = ["time", "Comp0.out[0]", "Comp0.out[1]"]
        t_three = best(lambda p: read_table(p, three), clean, args.repeat)
    print(f"{args.rows} rows x {args.columns + 1} columns, {size:.1f} MB")
    print(f"{'reader':34s} {'s':>7s} {'MB/s':>7s} {'vs baseline':>12s}")
    for name, t in (("baseline (csv + float per cell)", t_base), ("read_table", t_fast),
                    ("read_table, 3 columns", t_three), ("read_table, careful path", t_careful)):
        print(f"{name:34s} {t:7.3f} {size / t:7.1f} {t_base / t:11.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
