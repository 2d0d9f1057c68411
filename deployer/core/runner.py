"""The engine's compiled mode, chunk by chunk: whether the schedule runs as one kernel now
(deployer/core/compiled.py), for how many ticks, and what follows a chunk.

A chunk ends before the next scheduled statement or the end of the run, lasts about
CHUNK_SECONDS, and is not started for fewer than MIN_CHUNK ticks (its packing would
cost more than it saves). Ctrl-C and SIGTERM are held while a chunk runs and is written
back, so that the Python side is either before the chunk or after it, never between.
A step's status code is handled in its tick, and the rest of that tick runs
interpreted.
"""
from __future__ import annotations

import contextlib
import logging
import math
import signal
import threading
import time
from collections.abc import Iterator
from typing import TYPE_CHECKING

from .compiled import CompiledPlan, handle_status, live_refusal, numba_available, refusal
from .errors import LifecycleError
from .kernel_cache import CompileFailed
from .segments import Split, tick_ports

if TYPE_CHECKING:
    from .engine import Engine

log = logging.getLogger("deployer")


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Ctrl-C and SIGTERM wait until the block is done: a chunk's results are written back
    whole or not at all (in the main thread; elsewhere there is nothing to hold)."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    held = {signal.SIGINT, signal.SIGTERM}
    old = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


class KernelRunner:
    """The engine's compiled mode: whether the schedule runs as a kernel now, for how many
    ticks, and what follows a chunk."""

    #: Fewer ticks than this before the next event run interpreted: a chunk's packing
    #: costs about what 30 interpreted ticks of a small graph do.
    MIN_CHUNK = 32
    #: A chunk lasts about this long [s]: Ctrl-C, the console and the progress line wait for it.
    CHUNK_SECONDS = 0.05
    MAX_CHUNK = 1_000_000

    def __init__(self, engine: "Engine") -> None:
        self.engine = engine
        self.refusal = ""                   # why the last chunk did not run compiled
        self._shape: str | None = None      # refusal() of the current plan, once
        self._plan: CompiledPlan | None = None
        self._split: Split | None = None    # the plan cut around its Python components
        self._broken = False                # the plan's kernel failed: interpreted from now on
        self._chunk = 2000                  # ticks of the next chunk, adapted to CHUNK_SECONDS

    def forget(self) -> None:
        """The schedule changed: look at it again before the next chunk."""
        self._shape = None
        self._plan = None
        self._split = None
        self._broken = False

    def _refuse(self, why: str) -> int:
        if why != self.refusal:
            log.debug("the schedule runs interpreted: %s", why)
            self.refusal = why
        return 0

    def run(self, end: float | None) -> int:
        """Run a chunk of ticks as one kernel when the schedule allows it; return how many
        ran (0: it did not, and the interpreted tick runs instead)."""
        e = self.engine
        if e.clock.realtime or e.profile is not None or e._calls:
            return self._refuse("the run is paced, profiled or called into")
        if e.tick_hooks and tick_ports(e.tick_hooks) is None:
            return self._refuse("the run is sampled every tick by a hook that reads anything")
        if e._plan is None:
            e._build_plan()
        plan = e._plan
        if self._shape is None:
            self._shape = refusal(plan)  # type: ignore[arg-type]
        why = self._shape or live_refusal(plan) or (e.tick_hooks and "the run is recorded by tick") or ""
        clock = e.clock
        k0 = clock.tick
        ticks = self._chunk
        for limit in [s.time for s in e._scheduled[:1]] + ([] if end is None else [end]):
            ticks = min(ticks, _ticks_before(clock.dt_ns, k0, limit))  # stop before the loop would
        if why:
            return self._run_split(why, k0, ticks)
        if ticks < self.MIN_CHUNK:
            return 0            # too short to pay the packing: not a refusal of the schedule
        try:
            chunk = None
            for _ in range(2):        # no kernel yet, or one made for other sizes: make it
                if self._plan is None:
                    self._plan = CompiledPlan(plan)  # type: ignore[arg-type]
                started = time.perf_counter()
                with _signals_held():
                    chunk = self._plan.run(k0, ticks)
                    if chunk is not None:
                        clock.tick += chunk.done
                        break
                self._plan = None
            if chunk is None:
                raise LifecycleError("the components' sizes differ from those just compiled for")
        except Exception as exc:  # noqa: BLE001 - the Python side is as before the chunk
            again = isinstance(exc, CompileFailed) and exc.again
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
            self._shape = f"the compiled schedule failed ({type(exc).__name__}: {first})"
            self._broken = True             # not tried again as segments either
            if not again:
                log.warning("%s; the run goes on interpreted", self._shape)
            self._plan = None
            return self._refuse(self._shape)
        self.refusal = ""
        per_tick = (time.perf_counter() - started) / max(chunk.done, 1)
        self._chunk = int(min(self.MAX_CHUNK, max(self.MIN_CHUNK, self.CHUNK_SECONDS / max(per_tick, 1e-9))))
        if chunk.stopped is None:
            return chunk.done
        # a step's status code: its rule now, in its tick, then the rest of the tick
        handle_status(chunk.stopped, chunk.code)
        e._run_plan(clock.tick, start=chunk.stopped_at + 1)
        clock.tick += 1
        return chunk.done + 1

    def _run_split(self, why: str, k0: int, ticks: int) -> int:
        """The plan as segments around what keeps it from one kernel (deployer/core/segments.py)."""
        e = self.engine
        if self._split is None:
            self._split = Split(e, e._plan)  # type: ignore[arg-type]
        split = self._split
        if self._broken or not split.compilable() or not numba_available():
            return self._refuse(why)
        if ticks < self.MIN_CHUNK:
            return 0
        started = time.perf_counter()
        try:
            with _signals_held():
                done = split.run(k0, ticks)
        except Exception as exc:  # noqa: BLE001 - a fault of the split itself: interpreted on
            self._broken = True
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
            log.warning("the split schedule failed (%s: %s); the run goes on interpreted",
                        type(exc).__name__, first)
            return self._refuse(why)
        if not done:
            return self._refuse(why)
        self.refusal = f"{why} (the compiled components around it run as kernels)"
        per_tick = (time.perf_counter() - started) / done
        self._chunk = int(min(self.MAX_CHUNK, max(self.MIN_CHUNK, self.CHUNK_SECONDS / max(per_tick, 1e-9))))
        return done


def _ticks_before(dt_ns: int, k0: int, t: float) -> int:
    """How many ticks from tick ``k0`` start before time ``t`` (as the run loop and the
    scheduled statements compare it, within 1e-12 s)."""
    n = max(0, math.ceil((t - 1e-12) * 1e9 / dt_ns) - k0)
    while n > 0 and (k0 + n - 1) * dt_ns / 1e9 >= t - 1e-12:
        n -= 1
    while (k0 + n) * dt_ns / 1e9 < t - 1e-12:
        n += 1
    return n
