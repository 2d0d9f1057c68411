"""Run the benchmarks: ``python benchmarks/run.py [NAME ...] [--json OUT.json]``.

Names: peer, base, overhead, realtime, batch, memory (default: all, in that order).
Every benchmark prints its figures against a baseline run in the same process (plain
Python and bdsim for ``peer``, real time for ``base``, an empty loop for ``overhead``, a
bare sleep-then-spin loop for ``realtime``, sequential runs for ``batch``, the RSS after
deployment for ``memory``). ``realtime`` and ``memory`` are short by default: ``--full``
runs the issue's 60 s and one hour.
"""
from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).parent))

NAMES = ("peer", "base", "overhead", "realtime", "batch", "memory")


def _arguments(name: str, a: argparse.Namespace) -> dict[str, Any]:
    """The keyword arguments of ``NAME.measure`` from the command line."""
    return {"peer": {"duration": a.peer_seconds},
            "base": {"duration": a.base_seconds},
            "overhead": {},
            "realtime": {"duration": 60.0 if a.full else a.realtime_seconds},
            "batch": {"n": a.batch_n, "duration": a.batch_seconds, "workers": a.workers,
                      "scheduler": a.scheduler},
            "memory": {"duration": 3600.0 if a.full else a.memory_seconds}}[name]


def main(argv: list[str] | None = None) -> int:
    from deployer.batch import BatchError, BatchOptions   # here: the memory benchmark re-imports this module

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("names", nargs="*", metavar="NAME", help=f"one of {', '.join(NAMES)} (default: all)")
    p.add_argument("--json", metavar="OUT.json", help="write every benchmark's figures to this file")
    p.add_argument("--full", action="store_true", help="realtime for 60 s and memory for one simulated hour")
    p.add_argument("--peer-seconds", type=float, default=10.0, metavar="S", help="peer loop length (default 10)")
    p.add_argument("--base-seconds", type=float, default=10.0, metavar="S", help="base run length (default 10)")
    p.add_argument("--realtime-seconds", type=float, default=5.0, metavar="S", help="real-time run length (default 5)")
    p.add_argument("--memory-seconds", type=float, default=20.0, metavar="S",
                   help="recorded run length (default 20)")
    p.add_argument("--batch-n", type=int, default=8, metavar="N", help="number of batch variants (default 8)")
    p.add_argument("--batch-seconds", type=float, default=1.0, metavar="S", help="length of each variant (default 1)")
    BatchOptions.add_arguments(p)    # --scheduler, --workers: where the batch benchmark's runs go
    args = p.parse_args(argv)
    unknown = [n for n in args.names if n not in NAMES]
    if unknown:
        p.error(f"unknown benchmark {unknown[0]!r}; one of {', '.join(NAMES)}")
    results = {}
    for name in args.names or NAMES:
        # imported when needed: the memory benchmark's fresh process imports this
        # module again, and should not pay for scipy.signal and bdsim
        module = importlib.import_module(name)
        try:
            results[name] = module.measure(**_arguments(name, args))
        except BatchError as exc:    # no Dask, no scheduler, a run failed: one line, no traceback
            print(f"run.py {name}: {exc}", file=sys.stderr)
            return 2
        print(module.report(results[name]), flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
