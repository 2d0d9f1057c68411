"""MATH::Demux: split one vector into several."""
from __future__ import annotations

import numpy as np

from deployer.core import NewData, Property, TaskContext, component

from ._support import DynamicInterface, checked_vector


@component("MATH::Demux")
class Demux(TaskContext):
    """Split the event input ``in`` into consecutive parts ``out1`` .. ``outN`` of sizes
    ``output_sizes``."""

    number_of_outputs = Property("int", 2, "number of output ports")
    output_sizes = Property("ints", [], "size of each output (number_of_outputs entries)")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.dynamic = DynamicInterface(self)
        self.outputs: list = []

    def configure_hook(self) -> bool:
        n, sizes = self.number_of_outputs, list(self.output_sizes)
        self.require(n >= 1, f"{self.name}: property number_of_outputs must be at least 1, got {n}")
        self.require(len(sizes) == n, f"{self.name}: property output_sizes has {len(sizes)} entries "
                     f"({sizes}), expected {n} (number_of_outputs)")
        self.require(all(s >= 1 for s in sizes),
                     f"{self.name}: property output_sizes must be positive, got {sizes}")
        self.total = sum(sizes)
        self.bounds = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        self.dynamic.begin()
        self.in_ = self.dynamic.input("in", "doubles", event=True, size=self.total,
                                      doc="vector to split (sum of output_sizes)")
        self.outputs = [self.dynamic.output(f"out{i}", "doubles", size=s, doc=f"part {i}")
                        for i, s in enumerate(sizes, start=1)]
        self.dynamic.end()
        return True

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status != NewData:
            return
        x = checked_vector(self, "in", x, self.total)
        if x is None:
            return
        for i, port in enumerate(self.outputs):
            port.write(x[self.bounds[i]:self.bounds[i + 1]].copy())

    def cleanup_hook(self) -> None:
        self.dynamic.clear()
        self.outputs = []
