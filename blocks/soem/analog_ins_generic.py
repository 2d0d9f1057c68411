"""SOEM::AnalogInsGeneric: entries of AnalogMsg inputs picked into vectors of doubles."""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from deployer.core import NewData, Property, TaskContext, component
from deployer.core.msgs import Float32MultiArray
from deployer.core.samples import conform


def _not_empty(what: str) -> Callable[[TaskContext, list[int]], str | None]:
    def rule(comp: TaskContext, value: list[int]) -> str | None:
        return None if value else f"is empty; give one size per {what}"
    return rule


def _picks(comp: TaskContext, value: list[int]) -> str | None:
    """One entry per output element (all outputs in order)."""
    total = sum(comp.outport_dimensions)
    if len(value) == total:
        return None
    return (f"has {len(value)} entr{'y' if len(value) == 1 else 'ies'}, outport_dimensions {list(comp.outport_dimensions)} "
            f"sum to {total}")


def _inports(comp: TaskContext, value: list[int]) -> str | None:
    n = len(comp.inport_dimensions)
    for j, p in enumerate(value):
        if not 1 <= p <= n:
            return f"[{j}] is {p}, inputs are numbered 1..{n}"
    return _picks(comp, value)


def _entries(comp: TaskContext, value: list[int]) -> str | None:
    dims = comp.inport_dimensions
    for j, (p, e) in enumerate(zip(comp.from_which_inport, value)):
        if 1 <= p <= len(dims) and not 1 <= e <= dims[p - 1]:
            return f"[{j}] is {e}, input {p} has entries 1..{dims[p - 1]} (inport_dimensions)"
    return _picks(comp, value)


@component("SOEM::AnalogInsGeneric")
class AnalogInsGeneric(TaskContext):
    """Pick entries of N AnalogMsg inputs into M output vectors (doubles and ROS message).

    Output element ``j`` (over all outputs, in order) is entry ``from_which_entry[j]`` of
    input ``from_which_inport[j]``, both 1-based. Every update writes every output from
    the latest sample of each input (0 for an input that has not delivered yet). Every
    property shapes the ports or the picking, so configure checks them all and none can
    change while running.

    Bad data: a message's size follows the library's rule (missing values read as 0, extra
    ones are ignored, reported once: deployer/core/samples.py); NaN and inf are picked as
    they are, and a message whose values are not numbers reads as NaN, so the safeties
    behind the measurement see it.
    """

    inport_dimensions = Property("ints", [], "number of values of each AnalogMsg input "
                                 "(one entry per input port)", min=1,
                                 check=_not_empty("AnalogMsg input"), structural=True)
    outport_dimensions = Property("ints", [], "size of each output vector (one entry per output)",
                                  min=1, check=_not_empty("output"), structural=True)
    from_which_inport = Property("ints", [], "per output element (all outputs in order): the "
                                 "input it comes from, 1-based", check=_inports, structural=True)
    from_which_entry = Property("ints", [], "per output element: the entry of that input, 1-based",
                                check=_entries, structural=True)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._inputs: list = []
        self._vec_outs: list = []
        self._ros_outs: list = []
        self._dims: list[int] = []
        self._out_dims: list[int] = []
        self._latest: list[list[float]] = []  # the latest sample of each input, as floats
        self._picks: list[tuple[int, int]] = []  # (input, entry), 0-based

    def configure_hook(self) -> bool:
        # the core checked every (structural) property; keep what the ports are made of
        ins, outs = self._dims, self._out_dims = list(self.inport_dimensions), list(self.outport_dimensions)
        self._inputs = [self.add_input(f"beckhoffmsg_in_{i + 1}", "AnalogMsg", event=True,
                                       doc=f"AnalogMsg of {d} values from a slave")
                        for i, d in enumerate(ins)]
        for k, d in enumerate(outs):
            self._vec_outs.append(self.add_output(f"stdvect_out_{k + 1}", "doubles", size=d,
                                                  doc=f"{d} picked values"))
            self._ros_outs.append(self.add_output(f"rosmsg_out_{k + 1}", "std_msgs/Float32MultiArray",
                                                  doc=f"the same {d} values as a ROS message"))
        self._picks = [(p - 1, e - 1) for p, e in zip(self.from_which_inport, self.from_which_entry)]
        self._latest = [[0.0] * d for d in ins]
        return True

    def start_hook(self) -> bool:
        for port in self._inputs:
            self.require(port.connected(), f"{self.name}: input {port.name} is not connected "
                         f"(inport_dimensions has {len(self._dims)} entries)")
        return True

    def update_hook(self) -> None:
        for i, port in enumerate(self._inputs):
            status, msg = port.read()
            if status == NewData:
                # not a message with values: unreadable, so NaN
                values = getattr(msg, "values", msg)
                self._latest[i] = conform(self, port.name, values, self._dims[i]).tolist()
        # picked from the lists: numpy's scalar indexing costs ~0.3 us an element
        latest = self._latest
        picked = [latest[p][e] for p, e in self._picks]
        start = 0
        for vec, ros, d in zip(self._vec_outs, self._ros_outs, self._out_dims):
            part = np.array(picked[start:start + d], dtype=float)
            vec.write(part)
            ros.write(Float32MultiArray(part.astype(np.float32)))  # the field is data
            start += d

    def cleanup_hook(self) -> None:
        self._inputs, self._vec_outs, self._ros_outs = [], [], []   # the core removes the ports
