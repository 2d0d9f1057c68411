"""SOURCES::ConstantSignal: a constant vector."""
from __future__ import annotations

import logging

from deployer.core import Output, Property, TaskContext, component

from blocks.math._support import size_error, size_problem


@component("SOURCES::ConstantSignal")
class ConstantSignal(TaskContext):
    """Write the vector ``value`` every period."""

    vector_size = Property("int", 1, "number of elements")
    value = Property("array", [], "the constant (vector_size entries)", unit="unit of out")

    out = Output("doubles", size="vector_size", doc="value")

    def configure_hook(self) -> bool:
        self.require(self.vector_size >= 1,
                     f"{self.name}: property vector_size must be at least 1, got {self.vector_size}")
        return True

    def start_hook(self) -> bool:
        self.require(len(self.value) == self.vector_size,
                     size_error(self, "value", self.value, self.vector_size, "vector_size"))
        return True

    def update_hook(self) -> None:
        if len(self.value) != self.vector_size:  # a script resized value while running
            self.report_once("value", size_problem("value", self.value, self.vector_size,
                                                   "vector_size") + ": output held", logging.ERROR)
            return
        self.out.write(self.value.copy())
