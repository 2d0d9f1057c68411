"""MATH::Gain: element-wise gain."""
from __future__ import annotations

from deployer.core import Input, NewData, Output, Property, TaskContext, component

from ._support import Complaints, checked_vector, size_error


@component("MATH::Gain")
class Gain(TaskContext):
    """Multiply a vector element-wise by a gain vector: ``out = gain .* in``."""

    vectorsize = Property("int", 1, "number of elements (the real library spells it vectorsize)")
    gain = Property("array", [], "gain per element (vectorsize entries)", unit="out unit / in unit")

    in_ = Input("doubles", name="in", event=True, size="vectorsize", doc="signal")
    out = Output("doubles", size="vectorsize", doc="gain .* in")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.complaints = Complaints(self)

    def configure_hook(self) -> bool:
        self.require(self.vectorsize >= 1,
                     f"{self.name}: property vectorsize must be at least 1, got {self.vectorsize}")
        return True

    def start_hook(self) -> bool:
        self.require(len(self.gain) == self.vectorsize,
                     size_error(self, "gain", self.gain, self.vectorsize, "vectorsize"))
        self.complaints.clear()
        return True

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status == NewData:
            x = checked_vector(self.complaints, "in", x, self.vectorsize)
            if x is None:
                return
            if len(self.gain) != self.vectorsize:  # changed while running
                self.complaints.once("gain", size_error(self, "gain", self.gain, self.vectorsize,
                                                        "vectorsize") + ": sample skipped")
                return
            self.out.write(self.gain * x)
