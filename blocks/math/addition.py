"""MATH::Addition: element-wise sum of up to ten inputs."""
from __future__ import annotations

from deployer.core import Property, component
from deployer.core.kernel import KernelComponent


MAX_INPUTS = 10


@component("MATH::Addition")
class Addition(KernelComponent):
    """Element-wise sum of ``numberofinputs`` vectors; the event input ``in1_ev`` triggers it.

    Ports (made at configure): event ``in1_ev``, ``in2`` .. ``inN``, ``out``. An input that
    has not received data yet counts as zero (the real component sums its zero-initialised
    buffers); the others count with their latest sample.

    Bad data: sizes follow the library's rule (missing elements read as 0, extra ones are
    ignored, reported once: deployer/core/samples.py); NaN, inf and unreadable samples
    (NaN) are summed like any value, so ``out`` carries them to the safeties downstream.
    The maths is a compiled step (docs/writing-components.md, "A compiled step").
    """

    vectorsize = Property("int", 1, "number of elements per input", min=1, structural=True)
    numberofinputs = Property("int", 2, f"number of inputs, 1..{MAX_INPUTS}", min=1, max=MAX_INPUTS,
                              structural=True)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.inputs: list = []

    def configure_hook(self) -> bool:
        size = self.vectorsize
        self.inputs = [self.add_input("in1_ev", "doubles", event=True, size=size,
                                          doc="first summand; new data triggers the sum")]
        self.inputs += [self.add_input(f"in{i}", "doubles", size=size, doc=f"summand {i}")
                        for i in range(2, self.numberofinputs + 1)]
        self.out = self.add_output("out", "doubles", size=size, doc="element-wise sum")
        return True

    @staticmethod
    def step_kernel(p, x, flow, ports):  # type: ignore[no-untyped-def]
        """in1_ev + in2 + ... in that order (an input that never wrote reads as zeros),
        on each new sample of in1_ev."""
        k = len(ports) - 1
        if flow[0] != 2:
            flow[k] = 0
            return 0
        out, first = ports[k], ports[0]
        for e in range(out.size):
            total = first[e]
            for i in range(1, k):
                total = total + ports[i][e]
            out[e] = total
        return 0

    def cleanup_hook(self) -> None:
        self.inputs = []
