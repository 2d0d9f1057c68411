"""MATH::Addition: element-wise sum of up to ten inputs."""
from __future__ import annotations

import numpy as np

from deployer.core import NewData, NoData, Property, TaskContext, component
from deployer.core.samples import conform


MAX_INPUTS = 10


@component("MATH::Addition")
class Addition(TaskContext):
    """Element-wise sum of ``numberofinputs`` vectors; the event input ``in1_ev`` triggers it.

    Ports (made at configure): event ``in1_ev``, ``in2`` .. ``inN``, ``out``. An input that
    has not received data yet counts as zero (the real component sums its zero-initialised
    buffers); the others count with their latest sample.

    Bad data: sizes follow the library's rule (missing elements read as 0, extra ones are
    ignored, reported once: deployer/core/samples.py); NaN, inf and unreadable samples
    (NaN) are summed like any value, so ``out`` carries them to the safeties downstream.
    """

    vectorsize = Property("int", 1, "number of elements per input", min=1, structural=True)
    numberofinputs = Property("int", 2, f"number of inputs, 1..{MAX_INPUTS}", min=1, max=MAX_INPUTS,
                              structural=True)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.inputs: list = []
        self.held: list[np.ndarray] = []

    def configure_hook(self) -> bool:
        size = self.vectorsize
        self.inputs = [self.add_input("in1_ev", "doubles", event=True, size=size,
                                          doc="first summand; new data triggers the sum")]
        self.inputs += [self.add_input(f"in{i}", "doubles", size=size, doc=f"summand {i}")
                        for i in range(2, self.numberofinputs + 1)]
        self.out = self.add_output("out", "doubles", size=size, doc="element-wise sum")
        return True

    def start_hook(self) -> bool:
        self.held = [np.zeros(self.vectorsize) for _ in self.inputs]
        return True

    def update_hook(self) -> None:
        status, first = self.inputs[0].read()
        if status != NewData:
            return
        n = self.vectorsize
        first = conform(self, "in1_ev", first, n)
        total = None  # first + held[1] + ... in that order, a fresh array
        for i, port in enumerate(self.inputs[1:], start=1):
            status, x = port.read()
            if status != NoData:
                self.held[i] = conform(self, port.name, x, n)
            if total is None:
                total = first + self.held[i]  # the sum allocates: no copy of first needed
            else:
                total += self.held[i]
        self.out.write(first.copy() if total is None else total)

    def cleanup_hook(self) -> None:
        self.inputs = []
