"""Batch: N variants of the base test, sequentially and in parallel worker processes.

Each variant is a Monte Carlo draw of the physics: the run seed ``i`` draws the wheel
radii and mounting yaws of an imperfect base (1 % and 0.01 rad standard deviation) and
the bus noise. The baseline is the same N runs one after the other in this process;
the batch runs them with ``deployer.batch.run_batch``: on a local process pool (one
worker per core) by default, so on this 2-core machine the speed-up is bounded by 2, or
on a Dask cluster with ``scheduler`` (docs/batch.md; the cluster's start-up is part of
the batch's time). Aggregate simulated seconds per wall second.
"""
from __future__ import annotations

import os
import time
from typing import Any

from base_run import run_base

from deployer.batch import run_batch

PHYSICS = {"Soem.physics": "[base.variation.wheel_radius_std=0.01, base.variation.misalignment_std=0.01]"}


def variant(i: int, duration: float) -> dict[str, Any]:
    """Run variant ``i`` (seed i, imperfect base) for ``duration`` simulated seconds."""
    f = run_base(duration, seed=i, sets=PHYSICS)
    return {"seed": i, "sim_seconds": f["sim_seconds"], "norm2": f["norm2"], "tripped": f["tripped"]}


def _variant(args: tuple[int, float]) -> dict[str, Any]:
    # module-level, so that it pickles to the worker processes
    return variant(*args)


def measure(n: int = 8, duration: float = 1.0, workers: int | None = None,
            scheduler: str | None = None) -> dict[str, Any]:
    """``n`` variants of ``duration`` s, sequential then as a batch on ``workers`` processes
    (or on the Dask cluster of ``scheduler``: an address, or "local")."""
    if scheduler in (None, "local"):
        workers = workers or os.cpu_count() or 1
    variant(0, 0.01)  # warm up imports, so the sequential runs are not charged for them
    t0 = time.perf_counter()
    seq = [variant(i, duration) for i in range(n)]
    t_seq = time.perf_counter() - t0
    t0 = time.perf_counter()
    par = run_batch(_variant, [(i, duration) for i in range(n)], scheduler=scheduler, workers=workers)
    t_par = time.perf_counter() - t0
    same = all(a["norm2"] == b["norm2"] for a, b in zip(seq, par))
    sim = sum(r["sim_seconds"] for r in seq)
    return {"n": n, "duration": duration, "workers": workers, "scheduler": scheduler,
            "sequential_wall": t_seq, "parallel_wall": t_par, "sequential_sim_per_wall": sim / t_seq,
            "parallel_sim_per_wall": sim / t_par, "speedup": t_seq / t_par,
            "results_identical": same}


def _where(f: dict[str, Any]) -> str:
    if f.get("scheduler") is None:
        return f"{f['workers']} worker processes"
    if f["scheduler"] == "local":
        return f"a local Dask cluster of {f['workers']} workers"
    return f"the Dask cluster at {f['scheduler']}"


def report(f: dict[str, Any]) -> str:
    """Aggregate throughput of the batch against the sequential runs."""
    return "\n".join([
        f"batch ({f['n']} variants x {f['duration']:g} s, {_where(f)}):",
        f"  sequential {f['sequential_sim_per_wall']:8.2f} simulated s per wall s ({f['sequential_wall']:.1f} s)",
        f"  parallel   {f['parallel_sim_per_wall']:8.2f} simulated s per wall s ({f['parallel_wall']:.1f} s)",
        f"  speed-up {f['speedup']:.2f} x   (target: 256 variants at least 20 x); "
        f"results identical to the sequential runs: {f['results_identical']}",
    ])
