"""SOURCES::StepSignal: a step per element."""
from __future__ import annotations

import logging

import numpy as np

from deployer.core import Output, Property, TaskContext, component

from blocks.math._support import size_error


@component("SOURCES::StepSignal")
class StepSignal(TaskContext):
    """Per element: ``init_value`` before ``step_time`` (seconds since start), ``final_value``
    from then on. Time is the engine clock."""

    vector_size = Property("int", 1, "number of elements")
    step_time = Property("array", [], "time of the step per element, since start", unit="s")
    init_value = Property("array", [], "value before the step, per element", unit="unit of out")
    final_value = Property("array", [], "value from the step on, per element", unit="unit of out")

    out = Output("doubles", size="vector_size", doc="init_value or final_value")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.t_start = 0.0

    def configure_hook(self) -> bool:
        self.require(self.vector_size >= 1,
                     f"{self.name}: property vector_size must be at least 1, got {self.vector_size}")
        return True

    def start_hook(self) -> bool:
        for prop in ("step_time", "init_value", "final_value"):
            value = getattr(self, prop)
            self.require(len(value) == self.vector_size,
                         size_error(self, prop, value, self.vector_size, "vector_size"))
        self.t_start = self.time()
        return True

    def update_hook(self) -> None:
        if not len(self.step_time) == len(self.init_value) == len(self.final_value) == self.vector_size:
            self.report_once("sizes", "step_time/init_value/final_value no longer have "
                             f"vector_size ({self.vector_size}) entries: output held", logging.ERROR)
            return
        t = self.time() - self.t_start
        # the clock is tick * dt in floating point: a step due exactly on a tick must not slip
        self.out.write(np.where(t >= self.step_time - 1e-9, self.final_value, self.init_value))
