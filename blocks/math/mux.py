"""MATH::Mux: concatenate several vectors into one."""
from __future__ import annotations

import numpy as np

from deployer.core import NewData, NoData, Property, TaskContext, component
from deployer.core.samples import conform



@component("MATH::Mux")
class Mux(TaskContext):
    """Concatenate ``in1`` .. ``inN`` (sizes ``input_sizes``) into ``out``; new data on the
    event input ``in1`` triggers it.

    An input that has not received data yet contributes zeros; the others their latest
    sample. Bad data: sizes follow the library's rule (missing elements read as 0, extra
    ones are ignored, reported once: deployer/core/samples.py); NaN and inf are copied to
    ``out`` as they are, and an unreadable sample contributes NaN.
    """

    number_of_inputs = Property("int", 2, "number of input ports", min=1, structural=True)
    input_sizes = Property("ints", [], "size of each input (number_of_inputs entries)",
                           size="number_of_inputs", min=1, structural=True)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.inputs: list = []
        self.held: list[np.ndarray] = []

    def configure_hook(self) -> bool:
        sizes = self.sizes = list(self.input_sizes)
        self.inputs = [self.add_input("in1", "doubles", event=True, size=sizes[0],
                                          doc="first part; new data triggers the output")]
        self.inputs += [self.add_input(f"in{i}", "doubles", size=s, doc=f"part {i}")
                        for i, s in enumerate(sizes[1:], start=2)]
        self.out = self.add_output("out", "doubles", size=sum(sizes), doc="in1, in2, ... concatenated")
        return True

    def start_hook(self) -> bool:
        self.held = [np.zeros(s) for s in self.sizes]
        return True

    def update_hook(self) -> None:
        status, first = self.inputs[0].read()
        if status != NewData:
            return
        self.held[0] = conform(self, "in1", first, self.sizes[0])
        for i in range(1, len(self.inputs)):
            status, x = self.inputs[i].read()
            if status != NoData:
                self.held[i] = conform(self, self.inputs[i].name, x, self.sizes[i])
        self.out.write(np.concatenate(self.held))

    def cleanup_hook(self) -> None:
        self.inputs = []
