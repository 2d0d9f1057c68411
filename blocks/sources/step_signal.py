"""SOURCES::StepSignal: a step per element."""
from __future__ import annotations

import numpy as np

from deployer.core import Output, Property, TaskContext, component


@component("SOURCES::StepSignal")
class StepSignal(TaskContext):
    """Per element: ``init_value`` before ``step_time`` (seconds since start), ``final_value``
    from then on. Time is the engine clock.

    Start fails unless the three arrays have ``vector_size`` finite entries; a write while
    running takes effect at the next period, and a bad one is refused (the old value stays).
    """

    vector_size = Property("int", 1, "number of elements", min=1, structural=True)
    step_time = Property("array", [], "time of the step per element, since start", unit="s",
                         size="vector_size")
    init_value = Property("array", [], "value before the step, per element", unit="unit of out",
                          size="vector_size")
    final_value = Property("array", [], "value from the step on, per element", unit="unit of out",
                           size="vector_size")

    out = Output("doubles", size="vector_size", doc="init_value or final_value")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.t_start = 0.0

    def start_hook(self) -> bool:
        self.t_start = self.time()
        return True

    def update_hook(self) -> None:
        t = self.time() - self.t_start
        # the clock is tick * dt in floating point: a step due exactly on a tick must not slip
        self.out.write(np.where(t >= self.step_time - 1e-9, self.final_value, self.init_value))
