"""MATH::SmallerLarger: compare each element with a bound, one boolean output per element."""
from __future__ import annotations

import logging

import numpy as np

from deployer.core import NewData, Property, TaskContext, component
from deployer.core.msgs import Bool

from ._support import DynamicInterface, checked_vector, size_error


@component("MATH::SmallerLarger")
class SmallerLarger(TaskContext):
    """Per element k (over all inputs, in order): is ``x_k < bound_k`` (smaller 1) or
    ``x_k > bound_k`` (smaller 0)? Strict comparisons.

    Ports (made at configure): event ``in1`` .. ``inN`` (``input_sizes``); one output per
    element, ``out1`` .. ``outK`` (bool) or, with ``direct_to_ROS``, ``outmsg1`` ..
    ``outmsgK`` (std_msgs/Bool). A new sample on an input writes the outputs of its elements.
    """

    numberofinports = Property("int", 1, "number of input ports")
    input_sizes = Property("ints", [], "size of each input port (numberofinports entries)")
    bound_values = Property("array", [], "bound per element over all inputs", unit="unit of in")
    smaller = Property("ints", [], "per element: 1 means true when x < bound, 0 when x > bound")
    direct_to_ROS = Property("bool", False, "outputs are std_msgs/Bool outmsg<k> instead of bool out<k>")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.dynamic = DynamicInterface(self)
        self.inputs: list = []
        self.outputs: list = []
        self.total = 0
        self.spans: list[tuple[int, int]] = []

    def configure_hook(self) -> bool:
        n, sizes = self.numberofinports, list(self.input_sizes)
        self.require(n >= 1, f"{self.name}: property numberofinports must be at least 1, got {n}")
        self.require(len(sizes) == n, f"{self.name}: property input_sizes has {len(sizes)} entries "
                     f"({sizes}), expected {n} (numberofinports)")
        self.require(all(s >= 1 for s in sizes),
                     f"{self.name}: property input_sizes must be positive, got {sizes}")
        self.total = sum(sizes)
        self.dynamic.begin()
        self.inputs = [self.dynamic.input(f"in{i}", "doubles", event=True, size=s, doc=f"signal {i}")
                       for i, s in enumerate(sizes, start=1)]
        if self.direct_to_ROS:
            self.outputs = [self.dynamic.output(f"outmsg{k}", "std_msgs/Bool", doc=f"comparison of element {k}")
                            for k in range(1, self.total + 1)]
        else:
            self.outputs = [self.dynamic.output(f"out{k}", "bool", doc=f"comparison of element {k}")
                            for k in range(1, self.total + 1)]
        self.dynamic.end()
        self.offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        self.spans = list(zip(self.offsets[:-1].tolist(), self.offsets[1:].tolist()))  # (lo, hi) per input
        return True

    def start_hook(self) -> bool:
        self.require(len(self.bound_values) == self.total,
                     size_error(self, "bound_values", self.bound_values, self.total, "sum of input_sizes"))
        self.require(len(self.smaller) == self.total,
                     size_error(self, "smaller", self.smaller, self.total, "sum of input_sizes"))
        self.require(all(s in (0, 1) for s in self.smaller),
                     f"{self.name}: property smaller must hold only 0 or 1, got {list(self.smaller)}")
        return True

    def update_hook(self) -> None:
        if not len(self.bound_values) == len(self.smaller) == self.total:  # changed while running
            self.report_once("bounds", f"bound_values/smaller no longer have {self.total} entries: "
                             "samples skipped", logging.ERROR)
            return
        # plain floats and ints: the same comparisons without numpy scalars
        bounds = _plain(self.bound_values)
        smaller, ros = self.smaller, self.direct_to_ROS
        for port, (lo, hi) in zip(self.inputs, self.spans):
            status, x = port.read()
            if status != NewData:
                continue
            x = checked_vector(self, port.name, x, hi - lo)
            if x is None:
                continue
            for k, xk in enumerate(x.tolist(), start=lo):
                result = bool(xk < bounds[k]) if smaller[k] == 1 else bool(xk > bounds[k])
                self.outputs[k].write(Bool(result) if ros else result)

    def cleanup_hook(self) -> None:
        self.dynamic.clear()
        self.inputs, self.outputs = [], []


def _plain(values: object) -> list:
    """An array property's entries as Python floats (a list as it is)."""
    return values.tolist() if isinstance(values, np.ndarray) else list(values)
