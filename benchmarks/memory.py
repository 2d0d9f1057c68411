"""Memory: peak RSS of a base run recording 50 signals at 1 kHz (the recorder streams).

Runs in a fresh process (so the peak is the run's own), records the first 50 vector
entries of the graph's output ports to a CSV every tick, and samples the resident set
size every simulated second. The baseline is the RSS once the script is deployed, just
before the run starts: a streaming recorder keeps the peak near it however long the
run. Short by default (``--memory-seconds`` or ``--full`` for the one-hour run).
"""
from __future__ import annotations

import multiprocessing
import os
import resource
import tempfile
from typing import Any

SIGNALS = 50


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def _worker(duration: float, queue: Any) -> None:
    import base_run

    samples: list[tuple[float, float]] = []

    def setup(session: Any) -> None:
        def start() -> None:   # at the run: every port exists by then
            if session.records:
                return
            ports, columns = [], 0
            for comp in session.engine.components.values():
                for p in comp.all_ports():
                    if columns < SIGNALS and p.direction == "out" and p.type == "doubles" and p.size:
                        take = min(p.size, SIGNALS - columns)
                        if take == p.size:
                            ports.append(p.full_name)
                            columns += take
            samples.append((session.engine.now(), _rss_mb()))
            session.record_to(csv, ports)
            count = [0]

            def sample(t: float) -> None:
                count[0] += 1
                if count[0] % 1000 == 0:
                    samples.append((t, _rss_mb()))
            session.engine.tick_hooks.append(sample)
        session.on_run.append(start)

    with tempfile.TemporaryDirectory() as tmp:
        csv = os.path.join(tmp, "memory.csv")
        # the test trajectory lasts 85 s: played in a loop, a run lasts as long as asked
        f = base_run.run_base(duration, sets={"Trajectory.loop": "true"}, setup=setup, workdir=tmp)
        size = os.path.getsize(csv)
        with open(csv) as fh:
            columns = len(fh.readline().split(",")) - 1
    peak = max(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, *(m for _, m in samples))
    queue.put({"sim_seconds": f["sim_seconds"], "wall_seconds": f["wall_seconds"],
               "columns": columns, "csv_mb": size / 2**20, "baseline_rss_mb": samples[0][1],
               "final_rss_mb": samples[-1][1], "peak_rss_mb": peak, "rss_samples": samples})


def measure(duration: float = 20.0) -> dict[str, Any]:
    """Peak RSS [MB] of a ``duration`` s recorded base run, in a fresh process."""
    ctx = multiprocessing.get_context("spawn")
    queue = ctx.Queue()
    proc = ctx.Process(target=_worker, args=(duration, queue))
    proc.start()
    out = queue.get()
    proc.join()
    out["growth_mb"] = out["final_rss_mb"] - out["baseline_rss_mb"]
    return out


def report(f: dict[str, Any]) -> str:
    """Peak RSS against the baseline and the target."""
    return "\n".join([
        f"memory ({f['sim_seconds']:g} simulated s recording {f['columns']} signals at 1 kHz, "
        f"{f['csv_mb']:.1f} MB of CSV):",
        f"  RSS after deployment {f['baseline_rss_mb']:7.1f} MB, at the end {f['final_rss_mb']:7.1f} MB "
        f"(growth {f['growth_mb']:+.1f} MB), peak {f['peak_rss_mb']:7.1f} MB   (target: under 300 MB for one hour)",
    ])
