"""The full ``sergio/base.ops`` graph on the simulated bus: simulated seconds per wall second.

Real time is the baseline (1.0); the CPU-time figure is given too, because on a shared
machine the wall clock also counts the other processes' time slices.
"""
from __future__ import annotations

from typing import Any

from base_run import run_base


def measure(duration: float = 10.0, seed: int = 0) -> dict[str, Any]:
    """Run the base test ``duration`` simulated seconds (after the script's setup)."""
    f = run_base(duration, seed)
    sim, wall, cpu = f["sim_seconds"], f["wall_seconds"], f["cpu_seconds"]
    return {"sim_seconds": sim, "wall_seconds": wall, "cpu_seconds": cpu,
            "sim_per_wall": sim / wall, "sim_per_cpu": sim / cpu,
            "us_per_tick_wall": wall / (sim * 1000.0) * 1e6, "norm2": f["norm2"],
            "maximum": f["maximum"], "tripped": f["tripped"], "jit_refusal": f["jit_refusal"],
            "with_step": f["with_step"], "components": f["components"]}


def report(f: dict[str, Any]) -> str:
    """Simulated seconds per wall (and CPU) second against the target."""
    return "\n".join([
        f"base graph ({f['sim_seconds']:g} simulated s, sergio/base.ops on the simulated bus):",
        f"  {f['sim_per_wall']:8.2f} x real time (wall, {f['us_per_tick_wall']:.0f} us per 1 ms tick)"
        "   (target: at least 50 x)",
        f"  {f['sim_per_cpu']:8.2f} x real time (process CPU time)",
        f"  velocity error 2-norm {', '.join(f'{v:.6g}' for v in f['norm2'])}; safety tripped: {f['tripped']}",
        f"  compiled: {'yes' if not f['jit_refusal'] else 'no, ' + f['jit_refusal']}; "
        f"{f['with_step']} of {f['components']} components have a compilable step",
    ])
