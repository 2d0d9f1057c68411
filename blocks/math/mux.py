"""MATH::Mux: concatenate several vectors into one."""
from __future__ import annotations

import numpy as np

from deployer.core import NewData, NoData, Property, TaskContext, component

from ._support import DynamicInterface, checked_vector


@component("MATH::Mux")
class Mux(TaskContext):
    """Concatenate ``in1`` .. ``inN`` (sizes ``input_sizes``) into ``out``; new data on the
    event input ``in1`` triggers it.

    An input that has not received data yet contributes zeros; a bad sample on ``in2..``
    is skipped and that input keeps its last good value.
    """

    number_of_inputs = Property("int", 2, "number of input ports")
    input_sizes = Property("ints", [], "size of each input (number_of_inputs entries)")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.dynamic = DynamicInterface(self)
        self.inputs: list = []
        self.held: list[np.ndarray] = []

    def configure_hook(self) -> bool:
        n, sizes = self.number_of_inputs, list(self.input_sizes)
        self.require(n >= 1, f"{self.name}: property number_of_inputs must be at least 1, got {n}")
        self.require(len(sizes) == n, f"{self.name}: property input_sizes has {len(sizes)} entries "
                     f"({sizes}), expected {n} (number_of_inputs)")
        self.require(all(s >= 1 for s in sizes),
                     f"{self.name}: property input_sizes must be positive, got {sizes}")
        self.sizes = sizes
        self.dynamic.begin()
        self.inputs = [self.dynamic.input("in1", "doubles", event=True, size=sizes[0],
                                          doc="first part; new data triggers the output")]
        self.inputs += [self.dynamic.input(f"in{i}", "doubles", size=s, doc=f"part {i}")
                        for i, s in enumerate(sizes[1:], start=2)]
        self.out = self.dynamic.output("out", "doubles", size=sum(sizes), doc="in1, in2, ... concatenated")
        self.dynamic.end()
        return True

    def start_hook(self) -> bool:
        self.held = [np.zeros(s) for s in self.sizes]
        return True

    def update_hook(self) -> None:
        status, first = self.inputs[0].read()
        if status != NewData:
            return
        first = checked_vector(self, "in1", first, self.sizes[0])
        if first is None:
            return
        self.held[0] = first
        for i in range(1, len(self.inputs)):
            status, x = self.inputs[i].read()
            if status != NoData:
                x = checked_vector(self, self.inputs[i].name, x, self.sizes[i])
                if x is not None:
                    self.held[i] = x
        self.out.write(np.concatenate(self.held))

    def cleanup_hook(self) -> None:
        self.dynamic.clear()
        self.inputs = []
