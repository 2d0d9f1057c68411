"""Testing one component: ``Harness`` puts it alone in an engine, feeds its inputs from
driver ports and captures every sample it writes. The project's own tests use it; so can
yours, without the checkout::

    from deployer.testing import Harness
    h = Harness(MyGain, {"vectorsize": 2, "gain": [2.0, 3.0]})
    h.feed("in", np.array([1.0, 1.0]))
    h.step()
    assert h.output("out").tolist() == [2.0, 3.0]
"""
from __future__ import annotations

from typing import Any

from deployer.core import Activity, ConnPolicy, Engine, OutputPort, TaskContext, connect


class _Tap:
    """Records every sample written to an output port."""

    def __init__(self) -> None:
        self.samples: list[Any] = []

    def push(self, sample: Any) -> None:
        self.samples.append(sample)


class _Driver(TaskContext):
    """Owns the output ports that feed the component under test."""


class Harness:
    """Deploy ``cls`` alone: set properties, configure, connect a driver port to every
    input (``post`` properties are set after configure, for dynamic ones), start.

    ``period`` > 0 gives the component a periodic activity; otherwise it is event-driven
    and runs in the tick when an event port is fed.
    """

    def __init__(self, cls: type, props: dict[str, Any] | None = None, post: dict[str, Any] | None = None,
                 name: str = "uut", period: float = 0.0, start: bool = True, tick: float = 0.001) -> None:
        self.engine = Engine()
        self.comp = cls(name)
        self.engine.add(self.comp)
        # a periodic driver fixes the base tick even for event-driven components
        self.driver = self.engine.add(_Driver("driver"))
        self.engine.set_activity(self.driver, Activity(tick))
        if period > 0:
            self.engine.set_activity(self.comp, Activity(period))
        for k, v in (props or {}).items():
            self.comp.property(k).set(v)
        self.configured = self.comp.configure()
        for k, v in (post or {}).items():
            self.comp.property(k).set(v)
        self.feeds: dict[str, OutputPort] = {}
        self.taps: dict[str, _Tap] = {}
        if self.configured:
            self.wire()
            if start:
                self.started = self.comp.start()

    def wire(self) -> None:
        """Connect a driver port to every input and a tap to every output."""
        for port in self.comp.all_ports():
            if port.direction == "in" and port.path not in self.feeds:
                out = self.driver.add_output("feed_" + port.path.replace(".", "_"), port.type, size=port.size)
                connect(out, port, ConnPolicy())
                self.feeds[port.path] = out
            elif port.direction == "out" and port.path not in self.taps:
                tap = _Tap()
                port.sinks.append(tap)
                self.taps[port.path] = tap

    def feed(self, port: str, sample: Any) -> None:
        """Write ``sample`` to the input ``port`` (triggers an event port)."""
        self.feeds[port].write(sample)

    def step(self, n: int = 1) -> None:
        """Run ``n`` engine ticks."""
        for _ in range(n):
            self.engine.step()

    def run(self, feeds: dict[str, Any], n: int = 1) -> None:
        """Feed every port in ``feeds`` then run one tick, ``n`` times."""
        for _ in range(n):
            for k, v in feeds.items():
                self.feed(k, v)
            self.engine.step()

    def output(self, port: str) -> Any:
        """The last sample written to output ``port`` (None if never written)."""
        return self.comp.port(port).last if "." not in port else self.taps[port].samples[-1]

    def outputs(self, port: str) -> list[Any]:
        """Every sample written to output ``port`` since wiring."""
        return self.taps[port].samples
