"""MATH::Integrator: integrate a vector over the engine clock."""
from __future__ import annotations

import numpy as np

from deployer.core import Input, NewData, NoData, Output, Property, TaskContext, component

from ._support import checked_vector


@component("MATH::Integrator")
class Integrator(TaskContext):
    """Integrate each element over time: ``out += in * dt`` (rectangle rule on the new sample).

    ``dt`` is the engine-clock time since the previous sample on ``in`` (the first sample
    after start contributes nothing: the integral starts there), so an event-driven
    integrator fed at any rate integrates correctly. A new ``true`` on ``reset`` sets the
    state to the last ``initial`` sample (zeros if none) at that instant; start does the same.
    """

    vector_size = Property("int", 1, "number of elements")

    in_ = Input("doubles", name="in", event=True, size="vector_size", doc="integrand [unit/s]")
    reset = Input("bool", event=True, doc="a new true sample resets the state to initial")
    initial = Input("doubles", size="vector_size", doc="value the state resets to [unit]")
    out = Output("doubles", size="vector_size", doc="integral [unit]")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.integral = np.zeros(0)
        self.last_time: float | None = None

    def configure_hook(self) -> bool:
        self.require(self.vector_size >= 1,
                     f"{self.name}: property vector_size must be at least 1, got {self.vector_size}")
        return True

    def _initial(self) -> np.ndarray:
        status, x = self.initial.read()
        if status != NoData:
            x = checked_vector(self, "initial", x, self.vector_size)
            if x is not None:
                return x.copy()
        return np.zeros(self.vector_size)

    def start_hook(self) -> bool:
        self.integral = self._initial()
        self.last_time = None
        return True

    def update_hook(self) -> None:
        now = self.time()
        wrote = False
        status, r = self.reset.read()
        if status == NewData and bool(r):
            self.integral = self._initial()
            # the state is `initial` at this instant: a sample in the same tick covers time
            # before the reset and adds nothing
            self.last_time = now
            wrote = True
        status, x = self.in_.read()
        if status == NewData:
            x = checked_vector(self, "in", x, self.vector_size)
            if x is not None:
                if self.last_time is not None:
                    self.integral = self.integral + x * (now - self.last_time)
                self.last_time = now
                wrote = True
        if wrote:
            self.out.write(self.integral.copy())
