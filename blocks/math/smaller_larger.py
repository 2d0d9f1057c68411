"""MATH::SmallerLarger: compare each element with a bound, one boolean output per element."""
from __future__ import annotations

import numpy as np

from deployer.core import NewData, Property, TaskContext, component
from deployer.core.msgs import Bool
from deployer.core.samples import conform

from ._support import one_per_element

_ONE_PER_ELEMENT = one_per_element("input_sizes")


@component("MATH::SmallerLarger")
class SmallerLarger(TaskContext):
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
    checks say true while all is well).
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

    def update_hook(self) -> None:
        # plain floats and ints: the same comparisons without numpy scalars
        bounds = self.bound_values.tolist()
        smaller, ros = self.smaller, self.direct_to_ROS
        for port, (lo, hi) in zip(self.inputs, self.spans):
            status, x = port.read()
            if status != NewData:
                continue
            for k, xk in enumerate(conform(self, port.name, x, hi - lo).tolist(), start=lo):
                if xk != xk:
                    self.report_once(f"{port.name}:nan", f"input {port.name} received NaN: it "
                                     "compares false either way, so its output reads false")
                result = bool(xk < bounds[k]) if smaller[k] == 1 else bool(xk > bounds[k])
                self.outputs[k].write(Bool(result) if ros else result)

    def cleanup_hook(self) -> None:
        self.inputs, self.outputs = [], []
