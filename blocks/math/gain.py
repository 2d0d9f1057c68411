"""MATH::Gain: element-wise gain."""
from __future__ import annotations

from deployer.core import Input, Output, Property, component
from deployer.core.kernel import Kernel, KernelComponent


@component("MATH::Gain")
class Gain(KernelComponent):
    """Multiply a vector element-wise by a gain vector: ``out = gain .* in``, on each new input.

    Its maths is a compiled step (docs/writing-components.md, "A compiled step"). Start fails unless ``gain`` has ``vectorsize`` finite entries (the core checks the
    declaration, before start and on every write while running).
    """

    vectorsize = Property("int", 1, "number of elements (the real library spells it vectorsize)",
                          min=1, structural=True)
    gain = Property("array", [], "gain per element (vectorsize entries)", unit="out unit / in unit",
                    size="vectorsize")

    in_ = Input("doubles", name="in", event=True, size="vectorsize", doc="signal")
    out = Output("doubles", size="vectorsize", doc="gain .* in")

    kernel = Kernel(params=("gain",))

    @staticmethod
    def step_kernel(p, x, flow, u, out):  # type: ignore[no-untyped-def]
        if flow[0] != 2:          # only new data is multiplied and written
            flow[1] = 0
            return 0
        for i in range(out.size):
            out[i] = p[i] * u[i]
        return 0
