"""Small test components for the runtime tests (not part of the library)."""
from __future__ import annotations

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext


class Counter(TaskContext):
    """Writes its update count and the engine time."""
    out = Output("doubles", size=2)

    def configure_hook(self) -> bool:
        self.n = 0
        return True

    def update_hook(self) -> None:
        self.n += 1
        self.out.write(np.array([float(self.n), self.time()]))


class Scale(TaskContext):
    """Event-driven gain; records the times it ran."""
    factor = Property("double", 2.0, "gain")
    inp = Input("doubles", name="in", event=True)
    aux = Input("doubles")
    out = Output("doubles")

    def configure_hook(self) -> bool:
        self.ran_at: list[float] = []
        return True

    def update_hook(self) -> None:
        self.ran_at.append(self.time())
        status, v = self.inp.read()
        if status == NewData:
            self.out.write(v * self.factor)


class Hooks(TaskContext):
    """Records every hook call; hooks can be told to refuse or raise."""
    refuse = Property("strings", [], "hooks that return False")
    explode = Property("strings", [], "hooks that raise")

    def __init__(self, name: str) -> None:
        self.calls: list[str] = []
        super().__init__(name)

    def _hook(self, name: str) -> bool:
        self.calls.append(name)
        if name in self.explode:
            raise RuntimeError(f"{name} exploded")
        return name not in self.refuse

    def configure_hook(self) -> bool:
        return self._hook("configure")

    def start_hook(self) -> bool:
        return self._hook("start")

    def update_hook(self) -> None:
        self._hook("update")

    def error_hook(self) -> None:
        self._hook("error")

    def stop_hook(self) -> None:
        self._hook("stop")

    def cleanup_hook(self) -> None:
        self._hook("cleanup")

    def exception_hook(self) -> None:
        self._hook("exception")


class Delay(TaskContext):
    """A unit delay: no direct feedthrough, so it may close a loop."""
    feedthrough = False
    inp = Input("doubles", name="in")
    out = Output("doubles")

    def configure_hook(self) -> bool:
        self.state_ = np.zeros(1)
        return True

    def update_hook(self) -> None:
        self.out.write(self.state_)
        status, v = self.inp.read()
        if status == NewData:
            self.state_ = v


#: A periodic ramp feeding an event-driven sink (USER:: types of tests/user_components.py):
#: the command-line tests' smallest deployment.
CHAIN = """
loadComponent("Ramp", "USER::Ramp")
setActivity("Ramp", 0.001, HighestPriority, ORO_SCHED_RT)
Ramp.slope = array(2.0)
loadComponent("Sink", "USER::Sink")
setActivity("Sink", 0.0, HighestPriority, ORO_SCHED_RT)
Ramp.configure
Sink.configure()
connect("Sink.in", "Ramp.out", ConnPolicy())
Ramp.start(); Sink.start();;
"""
