"""Real time: the base graph paced at 1 kHz on the wall clock, against a bare loop.

The baseline is the engine's own pacing (``RealtimeClock``: sleep to 200 us before the
deadline, then spin) with no work, in the same process, for the same number of ticks,
with what the OS grants a real-time run (``deployer.core.realtime``: SCHED_FIFO at the
script's highest ORO_SCHED_RT priority, locked memory, frozen garbage collector): it
shows what the machine itself allows. Short by default; ``--full`` runs 60 s each.
"""
from __future__ import annotations

from typing import Any

from deployer.core.clock import RealtimeClock
from deployer.core.realtime import realtime_process

from base_run import run_base


def bare_loop(seconds: float) -> dict[str, float]:
    """Deadline statistics of the sleep-then-spin pacing alone."""
    clock = RealtimeClock()
    with realtime_process(99) as setup:  # base.ops asks HighestPriority
        for _ in range(int(round(seconds * 1000))):
            clock.wait_for_tick()
            clock.tick += 1
    return {**clock.stats(), "setup": setup.describe()}


def measure(duration: float = 5.0) -> dict[str, Any]:
    """The bare loop, then the base graph, ``duration`` wall seconds each."""
    bare = bare_loop(duration)
    run = run_base(duration, realtime=True)
    graph = {**run["realtime"], "setup": run.get("realtime_setup", "")}
    return {"duration": duration, "bare": bare, "graph": graph,
            "miss_ratio": graph["miss_ratio"], "jitter_p99_us": graph["jitter_p99"] * 1e6,
            "jitter_mean_us": graph["jitter_mean"] * 1e6, "jitter_max_us": graph["jitter_max"] * 1e6,
            "bare_jitter_p99_us": bare["jitter_p99"] * 1e6}


def report(f: dict[str, Any]) -> str:
    """Deadline misses and jitter of both loops against the targets."""
    def line(name: str, s: dict[str, float]) -> str:
        return (f"  {name:10s} {s['ticks']:6d} ticks, {s['misses']:5d} misses ({100 * s['miss_ratio']:6.3f} %), "
                f"jitter mean {s['jitter_mean'] * 1e6:7.1f} us, p99 {s['jitter_p99'] * 1e6:8.1f} us, "
                f"max {s['jitter_max'] * 1e6:9.1f} us")
    return "\n".join([
        f"real time at 1 kHz for {f['duration']:g} s (targets: < 0.1 % missed, p99 jitter < 100 us):",
        line("bare loop", f["bare"]), line("base graph", f["graph"]), f"  granted: {f['graph']['setup']}"])
