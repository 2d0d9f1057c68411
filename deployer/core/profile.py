"""Where a tick's time goes: CPU time per component, measured inside the schedule.

``deployer --profile`` (or ``Engine.profile = Profile()``) compiles the fused schedule
with a ``perf_counter_ns`` pair around each component's turn (its update and its
slaves'), and around the whole tick, so the table names the components worth making
faster. The timer pair costs about 0.1 us a component, which the table includes. The times are
wall-clock: on a loaded machine they include the other processes' time slices.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Profile:
    """Nanoseconds and calls per component, and per tick overall."""
    entries: dict[str, list[int]] = field(default_factory=dict)  # name -> [ns, calls]
    tick_ns: int = 0
    ticks: int = 0

    def entry(self, name: str) -> list[int]:
        """The accumulator of component ``name`` (created on first use)."""
        return self.entries.setdefault(name, [0, 0])

    def rows(self) -> list[tuple[str, float, float, float]]:
        """(name, us per tick, us per call, share of the tick), slowest first."""
        ticks = max(self.ticks, 1)
        total = max(self.tick_ns, 1)
        out = [(name, ns / ticks / 1e3, ns / max(calls, 1) / 1e3, ns / total)
               for name, (ns, calls) in self.entries.items() if calls]
        return sorted(out, key=lambda r: -r[1])

    def report(self, top: int = 0, dt: float = 1e-3) -> str:
        """The table, ``top`` rows (0: all) and the rest of the tick (engine, hooks);
        ``dt`` the base tick in seconds."""
        if not self.ticks:
            return "profile: no tick ran"
        rows = self.rows()
        per_tick = self.tick_ns / self.ticks / 1e3
        lines = [f"profile: {self.ticks} ticks of {dt * 1e3:g} ms, {per_tick:.1f} us (wall) a tick: "
                 f"{dt * 1e6 / per_tick if per_tick else float('inf'):.2f} x real time",
                 f"  {'component':24s} {'us/tick':>9s} {'us/call':>9s} {'share':>7s}"]
        for name, us_tick, us_call, share in rows[:top or None]:
            lines.append(f"  {name:24s} {us_tick:9.1f} {us_call:9.1f} {100 * share:6.1f} %")
        rest = per_tick - sum(r[1] for r in rows)
        lines.append(f"  {'(engine, recorder, rest)':24s} {rest:9.1f} {'':9s} {100 * rest / per_tick:6.1f} %")
        return "\n".join(lines)
