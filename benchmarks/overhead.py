"""Runtime overhead: nanoseconds per component update, port write/read and event trigger.

Each figure is measured against an empty Python loop of the same length, in the same
process, so the printed ratios mean something on a noisy shared machine: the best of 15
short windows (a few milliseconds each), which the other processes' time slices mostly
leave alone.
"""
from __future__ import annotations

import time

import numpy as np

from deployer.core import Activity, Engine, Input, NewData, Output, TaskContext, connect


class _Nop(TaskContext):
    def update_hook(self) -> None:
        pass


class _Relay(TaskContext):
    inp = Input("doubles", name="in", event=True)
    out = Output("doubles")

    def update_hook(self) -> None:
        status, v = self.inp.read()
        if status == NewData:
            self.out.write(v)


class _Source(TaskContext):
    out = Output("doubles")

    def update_hook(self) -> None:
        self.out.write(self.sample)


def _best(fn, n: int, repeat: int = 15) -> float:
    """Best-of-``repeat`` seconds per iteration of ``fn(n)``."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(n)
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def measure(n: int = 5000) -> dict[str, float]:
    """Overheads in ns: ``empty_loop``, ``update``, ``write_read``, ``event_hop``."""
    def empty(k: int) -> None:
        for _ in range(k):
            pass

    base = _best(empty, n)

    e = Engine()
    nops = [e.add(_Nop(f"n{i}")) for i in range(10)]
    for c in nops:
        e.set_activity(c, Activity(0.001)); c.configure(); c.start()
    e.step()

    def ticks(k: int) -> None:
        for _ in range(k):
            e.step()
    tick_empty_engine = Engine()
    d = tick_empty_engine.add(_Nop("d")); tick_empty_engine.set_activity(d, Activity(0.001))
    tick_empty_engine.step()

    def ticks_one(k: int) -> None:
        for _ in range(k):
            tick_empty_engine.step()
    per_tick_10 = _best(ticks, n // 5)
    per_tick_0 = _best(ticks_one, n // 5)  # one stopped component: the tick's own cost
    update = (per_tick_10 - per_tick_0) / 10
    e.fused = False  # the same graph on the plain loop over the plan
    e.invalidate()
    update_plain = (_best(ticks, n // 5) - per_tick_0) / 10

    a, b = TaskContext("a"), TaskContext("b")
    out, inp = a.add_output("out", "doubles"), b.add_input("in", "doubles")
    connect(out, inp)
    x = np.zeros(4)

    def write_read(k: int) -> None:
        for _ in range(k):
            out.write(x)
            inp.read()
    wr = _best(write_read, n) - base

    e2 = Engine()
    src = e2.add(_Source("src")); src.sample = x
    e2.set_activity(src, Activity(0.001))
    relays = [e2.add(_Relay(f"r{i}")) for i in range(10)]
    prev = src.out
    for r in relays:
        connect(prev, r.inp)
        prev = r.out
    for c in (src, *relays):
        c.configure(); c.start()

    def chain(k: int) -> None:
        for _ in range(k):
            e2.step()
    per_chain = _best(chain, n // 5)
    hop = (per_chain - per_tick_0) / 10
    e2.fused = False  # the same chain with the hooks as written (port method calls)
    e2.invalidate()
    hop_plain = (_best(chain, n // 5) - per_tick_0) / 10
    return {"event_hop_plain_loop_ns": hop_plain * 1e9,"empty_loop_ns": base * 1e9, "update_ns": update * 1e9, "write_read_ns": wr * 1e9,
            "event_hop_ns": hop * 1e9, "tick_ns": per_tick_0 * 1e9,
            "update_plain_loop_ns": update_plain * 1e9,
            "update_vs_empty_loop": update / base, "event_hop_vs_empty_loop": hop / base}


def report(figures: dict[str, float]) -> str:
    """A readable table of the figures."""
    return "\n".join([
        "runtime overhead (best of 15, ns):",
        f"  empty Python loop iteration   {figures['empty_loop_ns']:9.1f}",
        f"  engine tick (one idle comp.)  {figures['tick_ns']:9.1f}",
        f"  component update              {figures['update_ns']:9.1f}   ({figures['update_vs_empty_loop']:.0f} x empty loop)",
        f"  component update, plain loop  {figures['update_plain_loop_ns']:9.1f}   (the fused schedule off)",
        f"  port write + read (DATA)      {figures['write_read_ns']:9.1f}",
        f"  event hop (write, trigger, read, update) {figures['event_hop_ns']:9.1f}   "
        f"({figures['event_hop_vs_empty_loop']:.0f} x empty loop; hooks specialised to their ports)",
        f"  event hop, plain loop         {figures['event_hop_plain_loop_ns']:9.1f}   (port method calls)",
    ])
