"""The documented rule of stale inputs (blocks/supervisory/checks.py), written out again
for the property tests of the components that use it (Safety, SafetyInterlock)."""
from __future__ import annotations


class ArrivalModel:
    """Per input: the last arrival, whether its first interval after a start was skipped,
    the recent intervals, and its period once three agree within a factor 1.5."""

    def reset_arrivals(self) -> None:
        self.last: dict[str, float] = {}
        self.skipped: set[str] = set()
        self.recent: dict[str, list[float]] = {}
        self.period: dict[str, float] = {}

    def arrive(self, name: str, t: float) -> None:
        if name in self.last:
            dt = t - self.last[name]
            if name not in self.skipped:
                self.skipped.add(name)        # the first interval after a start: not counted
            elif dt > 0 and name in self.period:
                self.period[name] = min(self.period[name], dt)
            elif dt > 0:
                r = self.recent[name] = [*self.recent.get(name, []), dt][-3:]
                if len(r) == 3 and max(r) <= 1.5 * min(r):
                    self.period[name] = min(r)
        self.last[name] = t

    def stale(self, t: float, periods: float) -> bool:
        """An input with a period has been silent for more than ``periods`` of it."""
        return any(t - self.last[n] > periods * p + 1e-9 for n, p in self.period.items())
