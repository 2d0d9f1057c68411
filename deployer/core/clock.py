"""The engine's clocks: simulated time by integer ticks, and the wall clock for real time."""
from __future__ import annotations

import time
from array import array
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .realtime import RealtimeSetup


class SimClock:
    """Simulated time: ``tick * dt`` exactly, so long runs do not drift."""

    realtime = False

    def __init__(self, dt_ns: int = 1_000_000) -> None:
        self.dt_ns = dt_ns
        self.tick = 0

    @property
    def dt(self) -> float:
        """The base tick in seconds."""
        return self.dt_ns / 1e9

    def now(self) -> float:
        """The time of the current tick, in seconds."""
        return self.tick * self.dt_ns / 1e9  # one rounding: 0.03, not 0.030000000000000002

    def wait_for_tick(self) -> None:
        """Simulated time never waits."""

    def report(self) -> str:
        return ""


class RealtimeClock(SimClock):
    """Wall-clock pacing: sleep until shortly before each deadline, then spin to it.

    Components still see the nominal tick time; the clock records how late each tick
    started (jitter) and how many ticks started after their successor's deadline (misses).
    """

    realtime = True
    SPIN_S = 200e-6  # sleep() on a stock kernel wakes up to ~100 us late: spin the rest

    def __init__(self, dt_ns: int = 1_000_000) -> None:
        super().__init__(dt_ns)
        self.start: float | None = None
        self.lateness = array("d")  # 8 bytes a tick: a one-hour real-time run keeps 29 MB
        self.misses = 0
        self.setup: RealtimeSetup | None = None  # what the OS granted the run

    def wait_for_tick(self) -> None:
        """Block until the wall clock reaches this tick's deadline; record the lateness."""
        now = time.perf_counter()
        if self.start is None:
            self.start = now - self.tick * self.dt
        deadline = self.start + self.tick * self.dt
        remaining = deadline - now
        if remaining > self.SPIN_S:
            time.sleep(remaining - self.SPIN_S)
        while time.perf_counter() < deadline:
            pass
        late = time.perf_counter() - deadline
        self.lateness.append(late)
        if late > self.dt:
            self.misses += 1

    def stats(self) -> dict[str, float]:
        """Deadline misses and jitter (mean, p99, max) in seconds."""
        lat = np.frombuffer(self.lateness, dtype=float) if self.lateness else np.zeros(1)
        return {"ticks": len(self.lateness), "misses": self.misses,
                "miss_ratio": self.misses / max(len(self.lateness), 1),
                "jitter_mean": float(lat.mean()), "jitter_p99": float(np.percentile(lat, 99)),
                "jitter_max": float(lat.max())}

    def report(self) -> str:
        s = self.stats()
        return (f"real time: {s['ticks']} ticks, {s['misses']} deadline misses "
                f"({100 * s['miss_ratio']:.3f} %), jitter mean {s['jitter_mean'] * 1e6:.1f} us, "
                f"p99 {s['jitter_p99'] * 1e6:.1f} us, max {s['jitter_max'] * 1e6:.1f} us"
                + (f"; {self.setup.describe()}" if self.setup is not None else ""))
