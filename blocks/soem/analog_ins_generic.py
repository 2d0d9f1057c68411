"""SOEM::AnalogInsGeneric: entries of AnalogMsg inputs picked into vectors of doubles."""
from __future__ import annotations

import math

import numpy as np

from deployer.core import NewData, Property, TaskContext, component
from deployer.core.msgs import Float32MultiArray


@component("SOEM::AnalogInsGeneric")
class AnalogInsGeneric(TaskContext):
    """Pick entries of N AnalogMsg inputs into M output vectors (doubles and ROS message).

    Output element ``j`` (over all outputs, in order) is entry ``from_which_entry[j]`` of
    input ``from_which_inport[j]``, both 1-based. Every update writes every output from
    the latest sample of each input (0 for an input that has not delivered yet). A
    message with fewer values than ``inport_dimensions`` says is ignored (the previous
    one is held), and NaN/inf entries hold their previous value; both logged once.
    """

    inport_dimensions = Property("ints", [], "number of values of each AnalogMsg input "
                                 "(one entry per input port)")
    outport_dimensions = Property("ints", [], "size of each output vector (one entry per output)")
    from_which_inport = Property("ints", [], "per output element (all outputs in order): the "
                                 "input it comes from, 1-based")
    from_which_entry = Property("ints", [], "per output element: the entry of that input, 1-based")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._inputs: list = []
        self._vec_outs: list = []
        self._ros_outs: list = []
        self._latest: list[np.ndarray] = []
        self._latest_floats: list[list[float]] = []  # the same samples as lists of floats
        self._src = np.zeros(0, dtype=int)
        self._entry = np.zeros(0, dtype=int)
        self._picks: list[tuple[int, int]] = []  # (_src, _entry) pairs as Python ints

    def configure_hook(self) -> bool:
        ins, outs = self.inport_dimensions, self.outport_dimensions
        self.require(len(ins) >= 1, f"{self.name}: property inport_dimensions is empty; "
                     "give one size per AnalogMsg input")
        self.require(len(outs) >= 1, f"{self.name}: property outport_dimensions is empty; "
                     "give one size per output")
        self.require(all(d >= 1 for d in ins),
                     f"{self.name}: property inport_dimensions must be >= 1 each, got {ins}")
        self.require(all(d >= 1 for d in outs),
                     f"{self.name}: property outport_dimensions must be >= 1 each, got {outs}")
        total = sum(outs)
        for prop in ("from_which_inport", "from_which_entry"):
            value = getattr(self, prop)
            self.require(len(value) == total,
                         f"{self.name}: property {prop} has {len(value)} entries, "
                         f"outport_dimensions {outs} sum to {total}")
        for j, (p, e) in enumerate(zip(self.from_which_inport, self.from_which_entry)):
            self.require(1 <= p <= len(ins),
                         f"{self.name}: property from_which_inport[{j}] is {p}, inputs are "
                         f"numbered 1..{len(ins)}")
            self.require(1 <= e <= ins[p - 1],
                         f"{self.name}: property from_which_entry[{j}] is {e}, input {p} has "
                         f"entries 1..{ins[p - 1]} (inport_dimensions)")
        self._remove_dynamic_ports()
        self._inputs = [self.add_input(f"beckhoffmsg_in_{i + 1}", "AnalogMsg", event=True,
                                       doc=f"AnalogMsg of {d} values from a slave")
                        for i, d in enumerate(ins)]
        for k, d in enumerate(outs):
            self._vec_outs.append(self.add_output(f"stdvect_out_{k + 1}", "doubles", size=d,
                                                  doc=f"{d} picked values"))
            self._ros_outs.append(self.add_output(f"rosmsg_out_{k + 1}", "std_msgs/Float32MultiArray",
                                                  doc=f"the same {d} values as a ROS message"))
        self._src = np.asarray(self.from_which_inport, dtype=int) - 1
        self._entry = np.asarray(self.from_which_entry, dtype=int) - 1
        self._picks = list(zip(self._src.tolist(), self._entry.tolist()))
        self._latest = [np.zeros(d) for d in ins]
        self._latest_floats = [[0.0] * d for d in ins]
        return True

    def start_hook(self) -> bool:
        for port in self._inputs:
            self.require(port.connected(), f"{self.name}: input {port.name} is not connected "
                         f"(inport_dimensions has {len(self.inport_dimensions)} entries)")
        return True

    def update_hook(self) -> None:
        for i, port in enumerate(self._inputs):
            status, msg = port.read()
            if status != NewData:
                continue
            dim = self.inport_dimensions[i]
            try:
                values = np.asarray(getattr(msg, "values", []), dtype=float).ravel()
            except (TypeError, ValueError):
                values = np.zeros(0)  # not numbers: handled as a short message
            if values.size < dim:
                self.report_once(f"size{i}", f"{port.name} delivered {values.size} values, "
                                 f"inport_dimensions says {dim}: holding the last good sample",
                                 until="configure")
                continue
            values = values[:dim]
            floats = values.tolist()
            if not all(map(math.isfinite, floats)):  # all_finite(values), on the list made anyway
                bad = ~np.isfinite(values)
                self.report_once(f"nan{i}", f"{port.name} delivered non-finite values "
                                 f"{list(values)}: holding their last good value",
                                 until="configure")
                values = np.where(bad, self._latest[i], values)
                floats = values.tolist()
            self._latest[i] = values
            self._latest_floats[i] = floats
        # picked from the lists: numpy's scalar indexing costs ~0.3 us an element
        latest = self._latest_floats
        try:
            picked = [latest[p][e] for p, e in self._picks]
        except IndexError:  # inport_dimensions shrank while running: numpy's own error, as before
            np.array([self._latest[p][e] for p, e in zip(self._src, self._entry)])
            raise
        start = 0
        for vec, ros, d in zip(self._vec_outs, self._ros_outs, self.outport_dimensions):
            part = np.array(picked[start:start + d], dtype=float)
            vec.write(part)
            ros.write(Float32MultiArray(part.astype(np.float32)))  # the field is data
            start += d

    def cleanup_hook(self) -> None:
        self._remove_dynamic_ports()

    def _remove_dynamic_ports(self) -> None:
        for port in [*self._inputs, *self._vec_outs, *self._ros_outs]:
            self.remove_port(port.name)
        self._inputs, self._vec_outs, self._ros_outs = [], [], []
