"""MATH::SmallerLarger: compare each element with a bound, one boolean output per element."""
from __future__ import annotations

import numpy as np

from typing import Any

from deployer.core import Property, component
from deployer.core.kernel import Kernel, KernelComponent
from deployer.core.msgs import Bool

from ._support import one_per_element

_ONE_PER_ELEMENT = one_per_element("input_sizes")


@component("MATH::SmallerLarger")
class SmallerLarger(KernelComponent):
    """Per element k (over all inputs, in order): is ``x_k < bound_k`` (smaller 1) or
    ``x_k > bound_k`` (smaller 0)? Strict comparisons.

    Ports (made at configure): event ``in1`` .. ``inN`` (``input_sizes``); one output per
    element, ``out1`` .. ``outK`` (bool) or, with ``direct_to_ROS``, ``outmsg1`` ..
    ``outmsgK`` (std_msgs/Bool). A new sample on an input writes the outputs of its elements.
    Start fails unless ``bound_values`` and ``smaller`` have one entry per element.

    Bad data: sizes follow the library's rule (missing elements read as 0, extra ones are
    ignored, reported once: deployer/core/samples.py). A NaN element compares false both
    ways, as in C++: its output is written false (reported once), which is what a
    Safety's additional safety trips on (SERGIO's motor-temperature and emergency-line
    checks say true while all is well). Its maths is a compiled step
    (docs/writing-components.md, "A compiled step"); with ``direct_to_ROS`` its message
    outputs keep it in Python.
    """

    numberofinports = Property("int", 1, "number of input ports", min=1, structural=True)
    input_sizes = Property("ints", [], "size of each input port (numberofinports entries)",
                           size="numberofinports", min=1, structural=True)
    bound_values = Property("array", [], "bound per element over all inputs", unit="unit of in",
                            check=_ONE_PER_ELEMENT)
    smaller = Property("ints", [], "per element: 1 means true when x < bound, 0 when x > bound",
                       min=0, max=1, check=_ONE_PER_ELEMENT)
    direct_to_ROS = Property("bool", False, "outputs are std_msgs/Bool outmsg<k> instead of bool out<k>",
                             structural=True)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.inputs: list = []
        self.outputs: list = []
        self.spans: list[tuple[int, int]] = []

    def configure_hook(self) -> bool:
        sizes = list(self.input_sizes)
        total = sum(sizes)
        self.inputs = [self.add_input(f"in{i}", "doubles", event=True, size=s, doc=f"signal {i}")
                       for i, s in enumerate(sizes, start=1)]
        if self.direct_to_ROS:
            self.outputs = [self.add_output(f"outmsg{k}", "std_msgs/Bool", doc=f"comparison of element {k}")
                            for k in range(1, total + 1)]
        else:
            self.outputs = [self.add_output(f"out{k}", "bool", doc=f"comparison of element {k}")
                            for k in range(1, total + 1)]
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int).tolist()
        self.spans = list(zip(offsets[:-1], offsets[1:]))  # (lo, hi) per input
        return True

    kernel = Kernel(params=("numberofinports", "bound_values", "smaller"))

    @staticmethod
    def step_kernel(p, x, flow, ports):  # type: ignore[no-untyped-def]
        n_in = int(p[0])
        total = len(ports) - n_in
        nan = 0                     # one bit per input that held NaN
        k = 0
        for m in range(n_in):
            u = ports[m]
            if flow[m] != 2:        # only a new sample writes its elements' outputs
                for e in range(u.size):
                    flow[n_in + k + e] = 0
                k += u.size
                continue
            for e in range(u.size):
                xk, bound = u[e], p[1 + k]
                if xk != xk:
                    nan |= 1 << m
                below = xk < bound if p[1 + total + k] == 1.0 else xk > bound
                ports[n_in + k][0] = 1.0 if below else 0.0
                k += 1
        return nan

    def on_status(self, code: int) -> None:
        for m, port in enumerate(self.inputs):
            if code >> m & 1:
                self.report_once(f"{port.name}:nan", f"input {port.name} received NaN: it "
                                 "compares false either way, so its output reads false")

    def output_sample(self, port: Any, value: Any) -> Any:
        if port.type == "std_msgs/Bool":            # direct_to_ROS: outmsg<k>
            return Bool(bool(value[0] != 0.0))
        return super().output_sample(port, value)

    def sample_floats(self, port: Any, sample: Any) -> Any:
        if isinstance(sample, Bool):
            return [1.0 if sample.data else 0.0]
        return super().sample_floats(port, sample)

    def cleanup_hook(self) -> None:
        self.inputs, self.outputs = [], []
