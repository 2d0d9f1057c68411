"""MATH::Demux: split one vector into several."""
from __future__ import annotations

import numpy as np

from deployer.core import NewData, Property, TaskContext, component
from deployer.core.samples import conform



@component("MATH::Demux")
class Demux(TaskContext):
    """Split the event input ``in`` into consecutive parts ``out1`` .. ``outN`` of sizes
    ``output_sizes``.

    Bad data: the size of ``in`` follows the library's rule (missing elements read as 0,
    extra ones are ignored, reported once: deployer/core/samples.py); NaN and inf are
    copied to the parts as they are, and an unreadable sample gives NaN parts.
    """

    number_of_outputs = Property("int", 2, "number of output ports", min=1, structural=True)
    output_sizes = Property("ints", [], "size of each output (number_of_outputs entries)",
                            size="number_of_outputs", min=1, structural=True)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.outputs: list = []

    def configure_hook(self) -> bool:
        sizes = list(self.output_sizes)
        self.total = sum(sizes)
        self.bounds = np.concatenate([[0], np.cumsum(sizes)]).astype(int).tolist()
        self.in_ = self.add_input("in", "doubles", event=True, size=self.total,
                                      doc="vector to split (sum of output_sizes)")
        self.outputs = [self.add_output(f"out{i}", "doubles", size=s, doc=f"part {i}")
                        for i, s in enumerate(sizes, start=1)]
        return True

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status != NewData:
            return
        x = conform(self, "in", x, self.total)
        for i, port in enumerate(self.outputs):
            port.write(x[self.bounds[i]:self.bounds[i + 1]].copy())

    def cleanup_hook(self) -> None:
        self.outputs = []
