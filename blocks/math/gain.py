"""MATH::Gain: element-wise gain."""
from __future__ import annotations

import logging

from deployer.core import Input, NewData, Output, Property, TaskContext, component

from ._support import checked_vector, size_error, size_problem


@component("MATH::Gain")
class Gain(TaskContext):
    """Multiply a vector element-wise by a gain vector: ``out = gain .* in``."""

    vectorsize = Property("int", 1, "number of elements (the real library spells it vectorsize)")
    gain = Property("array", [], "gain per element (vectorsize entries)", unit="out unit / in unit")

    in_ = Input("doubles", name="in", event=True, size="vectorsize", doc="signal")
    out = Output("doubles", size="vectorsize", doc="gain .* in")

    def configure_hook(self) -> bool:
        self.require(self.vectorsize >= 1,
                     f"{self.name}: property vectorsize must be at least 1, got {self.vectorsize}")
        return True

    def start_hook(self) -> bool:
        self.require(len(self.gain) == self.vectorsize,
                     size_error(self, "gain", self.gain, self.vectorsize, "vectorsize"))
        return True

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status == NewData:
            x = checked_vector(self, "in", x, self.vectorsize)
            if x is None:
                return
            if len(self.gain) != self.vectorsize:  # changed while running
                self.report_once("gain", size_problem("gain", self.gain, self.vectorsize,
                                                      "vectorsize") + ": sample skipped", logging.ERROR)
                return
            self.out.write(self.gain * x)
