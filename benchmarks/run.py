"""Run the benchmarks: ``python benchmarks/run.py [NAME ...] [--json OUT.json]``.

Names: overhead (more arrive with the performance work: peer, base, realtime, batch,
memory). Every benchmark prints its figures against a baseline run in the same process.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import overhead  # noqa: E402

BENCHMARKS = {"overhead": (overhead.measure, overhead.report)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("names", nargs="*", metavar="NAME", help=f"one of {', '.join(BENCHMARKS)} (default: all)")
    p.add_argument("--json", metavar="OUT.json")
    args = p.parse_args(argv)
    results = {}
    unknown = [n for n in args.names if n not in BENCHMARKS]
    if unknown:
        p.error(f"unknown benchmark {unknown[0]!r}; one of {', '.join(BENCHMARKS)}")
    for name in args.names or list(BENCHMARKS):
        measure, report = BENCHMARKS[name]
        results[name] = measure()
        print(report(results[name]))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
