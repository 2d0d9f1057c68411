"""MATH::Gain: element-wise gain."""
from __future__ import annotations

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.samples import conform


@component("MATH::Gain")
class Gain(TaskContext):
    """Multiply a vector element-wise by a gain vector: ``out = gain .* in``.

    Start fails unless ``gain`` has ``vectorsize`` finite entries (the core checks the
    declaration, before start and on every write while running).
    """

    vectorsize = Property("int", 1, "number of elements (the real library spells it vectorsize)",
                          min=1, structural=True)
    gain = Property("array", [], "gain per element (vectorsize entries)", unit="out unit / in unit",
                    size="vectorsize")

    in_ = Input("doubles", name="in", event=True, size="vectorsize", doc="signal")
    out = Output("doubles", size="vectorsize", doc="gain .* in")

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status == NewData:
            self.out.write(self.gain * conform(self, "in", x, self.vectorsize))
