"""SOURCES::ConstantSignal: a constant vector."""
from __future__ import annotations

from deployer.core import Output, Property, TaskContext, component


@component("SOURCES::ConstantSignal")
class ConstantSignal(TaskContext):
    """Write the vector ``value`` every period.

    Start fails unless ``value`` has ``vector_size`` finite entries; a write while running
    takes effect at the next period, and a bad one is refused (the old value stays).
    """

    vector_size = Property("int", 1, "number of elements", min=1, structural=True)
    value = Property("array", [], "the constant (vector_size entries)", unit="unit of out",
                     size="vector_size")

    out = Output("doubles", size="vector_size", doc="value")

    def update_hook(self) -> None:
        self.out.write(self.value.copy())
