"""MATH::Deadzone: zero inside a band, shifted outside."""
from __future__ import annotations

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component

from ._support import Complaints, checked_vector, size_error


@component("MATH::Deadzone")
class Deadzone(TaskContext):
    """Zero within ``+-width``, shifted towards zero by ``width`` outside (continuous).

    ``out = 0`` for ``|in| <= width``, ``out = in - sign(in) * width`` otherwise, so the
    output has no jump at the band edge (the convention of Simulink's Dead Zone block).
    """

    vector_size = Property("int", 1, "number of elements")
    width = Property("array", [], "half-width of the dead band per element, >= 0 "
                     "(vector_size entries)", unit="unit of in")

    in_ = Input("doubles", name="in", event=True, size="vector_size", doc="signal")
    out = Output("doubles", size="vector_size", doc="in with the band +-width removed")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.complaints = Complaints(self)

    def configure_hook(self) -> bool:
        self.require(self.vector_size >= 1,
                     f"{self.name}: property vector_size must be at least 1, got {self.vector_size}")
        return True

    def start_hook(self) -> bool:
        n = self.vector_size
        self.require(len(self.width) == n, size_error(self, "width", self.width, n, "vector_size"))
        self.require(bool(np.all(np.isfinite(self.width)) and np.all(self.width >= 0)),
                     f"{self.name}: property width must be finite and >= 0, got {self.width.tolist()}")
        self.complaints.clear()
        return True

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status == NewData:
            x = checked_vector(self.complaints, "in", x, self.vector_size)
            if x is None:
                return
            if len(self.width) != self.vector_size:  # changed while running
                self.complaints.once("width", size_error(self, "width", self.width, self.vector_size,
                                                         "vector_size") + ": sample skipped")
                return
            self.out.write(np.sign(x) * np.maximum(np.abs(x) - self.width, 0.0))
