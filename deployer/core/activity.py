"""Activities: what makes a component run (a period, an event, or a master)."""
from __future__ import annotations

from dataclasses import dataclass

#: Priority and scheduler constants scripts pass to setActivity; accepted and reported.
PRIORITIES = {"HighestPriority": 99, "LowestPriority": 0}
SCHEDULERS = {"ORO_SCHED_RT": 1, "ORO_SCHED_OTHER": 0}


@dataclass
class Activity:
    """How a component is executed.

    ``period > 0``: periodic; ``period == 0``: non-periodic, runs when an event port
    receives data or on ``trigger()``; ``slave``: runs only when its master runs (right
    after it) or on an explicit ``update()``.
    """
    period: float = 0.0
    priority: int = 0
    scheduler: int = 0
    slave: bool = False
    master: str = ""

    @property
    def kind(self) -> str:
        """``periodic``, ``non-periodic`` or ``slave``."""
        if self.slave:
            return "slave"
        return "periodic" if self.period > 0 else "non-periodic"

    def describe(self) -> str:
        """A one-line summary for ``ls`` and reports."""
        if self.slave:
            return f"slave of {self.master}" if self.master else "slave"
        if self.period > 0:
            return f"periodic {self.period:g} s ({1.0 / self.period:g} Hz), priority {self.priority}, scheduler {self.scheduler}"
        return f"non-periodic (event-driven), priority {self.priority}, scheduler {self.scheduler}"
