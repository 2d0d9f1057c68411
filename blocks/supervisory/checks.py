"""What every safety of the family watches besides its own signals: boolean checks made
at configure, and the freshness of every input.

Not a component: the Safety and the SafetyInterlock share these, so that both arm their
checks the same way and both notice an input that stopped arriving.
"""
from __future__ import annotations

import math
from typing import Any

from deployer.core import InputPort, NewData, TaskContext

#: Default ``stale_periods``: the thesis saw four EtherCAT frames lost in a row (3.6.3),
#: so a few more than that; at 1 kHz a silent chain trips within 11 ms.
STALE_PERIODS = 10


#: Consecutive intervals that must agree (within RATE_SPREAD) before an input counts as
#: periodic: a flag that is written only when it changes never does, and is never stale.
CONFIRM = 3
RATE_SPREAD = 1.5


class Freshness:
    """When an input last delivered, and its expected period once it has shown one.

    The first interval after a start is not used: its first sample may have waited in the
    connection since before the start. After that, ``CONFIRM`` consecutive intervals within
    a factor ``RATE_SPREAD`` of each other make the input periodic; its period is then the
    shortest interval seen (lost frames only ever lengthen an interval)."""
    __slots__ = ("last", "period", "recent", "periodic", "counted")

    def __init__(self, now: float) -> None:
        self.last = now
        self.period = math.inf
        self.recent: list[float] = []
        self.periodic = False
        self.counted = False

    def arrived(self, now: float) -> None:
        """A new sample at ``now``."""
        dt, self.last = now - self.last, now
        if not self.counted:
            self.counted = True
            return
        if dt <= 0.0:                    # several samples in one tick (a BUFFER connection)
            return
        if self.periodic:
            self.period = min(self.period, dt)
            return
        self.recent = [*self.recent, dt][-CONFIRM:]
        if len(self.recent) == CONFIRM and max(self.recent) <= RATE_SPREAD * min(self.recent):
            self.periodic, self.period = True, min(self.recent)


class StaleWatch:
    """Per input, its Freshness; ``problem(now)`` says which input has been silent for more
    than ``periods`` of its expected periods, and asks the component to wake up at the
    first tick at which one would be (``TaskContext.wake_after``), so that an event-driven
    safety whose trigger stopped still runs the check."""

    def __init__(self, comp: TaskContext) -> None:
        self.comp = comp
        self.inputs: dict[str, Freshness] = {}

    def clear(self) -> None:
        """Forget every input (at start)."""
        self.inputs = {}

    def arrived(self, port: str, now: float) -> None:
        """``port`` delivered a new sample at ``now``."""
        f = self.inputs.get(port)
        if f is None:
            self.inputs[port] = Freshness(now)
        else:
            f.arrived(now)

    def periodic(self, port: str) -> bool:
        """True once ``port`` has shown a steady period since the start."""
        f = self.inputs.get(port)
        return f is not None and f.periodic

    def period(self, port: str) -> float:
        """``port``'s expected period (inf until it is periodic)."""
        f = self.inputs.get(port)
        return f.period if f is not None else math.inf

    def problem(self, now: float, periods: int) -> str | None:
        """What is stale (for a trip reason), or None after asking for the next wake-up."""
        first = math.inf
        for port, f in self.inputs.items():
            if not f.periodic:           # no steady period to expect (yet, or ever)
                continue
            silent, allowed = now - f.last, periods * f.period
            if silent > allowed + 1e-9:
                return (f"no new {port} for {silent:g} s (its period is {f.period:g} s; more "
                        f"than {periods} periods: the chain upstream stopped)")
            first = min(first, allowed - silent)
        if first < math.inf:
            engine = self.comp.engine
            self.comp.wake_after(first + (0.5 * engine.clock.dt if engine is not None else 0.0))
        return None


class BoolChecks:
    """std_msgs/Bool inputs named by a strings property, made at configure.

    A check is armed by its first new ``true`` after start; a new ``false`` on an armed
    check is a failure (before that, ``false`` means "not ready yet", e.g. the torso
    encoders not initialised).
    """

    def __init__(self, comp: TaskContext, doc: str, event: bool = False) -> None:
        self.comp = comp
        self.doc = doc
        self.event = event  # new data on a check runs the component
        self.ports: list[InputPort] = []
        self.armed: set[str] = set()

    def make(self, names: list[str], prop: str) -> None:
        """(Re)make one input per name in ``configure_hook``, refusing a name that is
        another port of the component (the core removes them at cleanup)."""
        comp = self.comp
        taken = set(comp.ports) - {p.name for p in self.ports}
        for name in names:
            comp.require(name not in taken, f"{comp.name}: property {prop} names '{name}', which is "
                         "already a port of this component (or listed twice)")
            taken.add(name)
        self.ports = [comp.add_input(name, "std_msgs/Bool", event=self.event, doc=self.doc) for name in names]

    def clear(self) -> None:
        """Disarm every check (at start)."""
        self.armed = set()

    def require_connected(self, what: str) -> None:
        """Refuse to start while one is not connected."""
        for port in self.ports:
            self.comp.require(port.connected(), f"{self.comp.name}: {what} input {port.name} is not connected")

    def read(self, now: float, stale: StaleWatch) -> str | None:
        """Read every check; the first failure (for a trip reason), or None."""
        failed = None
        for port in self.ports:
            status, msg = port.read()
            if status != NewData:
                continue
            stale.arrived(port.name, now)
            if _flag(msg):
                self.armed.add(port.name)
            elif port.name in self.armed and failed is None:
                failed = port.name
        return failed

    @property
    def all_armed(self) -> bool:
        """True once every check said true since start."""
        return len(self.armed) == len(self.ports)


def _flag(msg: Any) -> bool:
    return bool(getattr(msg, "data", msg))
