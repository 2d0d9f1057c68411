"""SOURCES::ConstantSignal: a constant vector."""
from __future__ import annotations

from deployer.core import Output, Property, component
from deployer.core.kernel import Kernel, KernelComponent


@component("SOURCES::ConstantSignal")
class ConstantSignal(KernelComponent):
    """Write the vector ``value`` every period.

    Start fails unless ``value`` has ``vector_size`` finite entries; a write while running
    takes effect at the next period, and a bad one is refused (the old value stays). Its
    maths is a compiled step (docs/writing-components.md, "A compiled step").
    """

    vector_size = Property("int", 1, "number of elements", min=1, structural=True)
    value = Property("array", [], "the constant (vector_size entries)", unit="unit of out",
                     size="vector_size")

    out = Output("doubles", size="vector_size", doc="value")

    kernel = Kernel(params=("value",))

    @staticmethod
    def step_kernel(p, x, flow, out):  # type: ignore[no-untyped-def]
        for i in range(out.size):
            out[i] = p[i]
        return 0
