"""SOEM::AnalogOutsGeneric: vectors of doubles routed into the used slots of AnalogMsg outputs."""
from __future__ import annotations

import math

import numpy as np

from deployer.core import NewData, Property, TaskContext, component
from deployer.core.msgs import AnalogMsg


@component("SOEM::AnalogOutsGeneric")
class AnalogOutsGeneric(TaskContext):
    """Route N input vectors into M AnalogMsg outputs (the slaves' analog outputs).

    The outputs' slots, ``output_sizes`` of them per output and taken in order, are
    marked used (1) or unused (0) by ``output_positions``; the inputs' elements,
    concatenated in order, fill the used slots in order; unused slots are 0. Every
    update writes every output with the latest value of each input. A sample of the
    wrong size or with NaN/inf entries is not sent to the hardware: that input's
    slots (or the bad entries) go to 0, logged once. Stop writes zeros.
    """

    numberofinports = Property("int", 1, "number of input ports in1..inN")
    numberofoutports = Property("int", 1, "number of AnalogMsg output ports out1..outM")
    input_sizes = Property("ints", [], "size of each input vector (numberofinports entries)")
    output_sizes = Property("ints", [], "number of values of each output message "
                            "(numberofoutports entries)")
    output_positions = Property("ints", [], "per output slot, over all outputs in order: 1 used, "
                                "0 unused; the used count equals the total input size")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._inputs: list = []
        self._outputs: list = []
        self._values: list[np.ndarray] = []
        self._floats: list[list[float]] = []  # the same values as lists of floats
        self._used = np.zeros(0, dtype=int)
        self._used_list: list[int] = []  # _used as Python ints

    def configure_hook(self) -> bool:
        n, m = self.numberofinports, self.numberofoutports
        self.require(n >= 1, f"{self.name}: property numberofinports must be >= 1, got {n}")
        self.require(m >= 1, f"{self.name}: property numberofoutports must be >= 1, got {m}")
        self.require(len(self.input_sizes) == n,
                     f"{self.name}: property input_sizes has {len(self.input_sizes)} entries "
                     f"{self.input_sizes}, numberofinports is {n}")
        self.require(len(self.output_sizes) == m,
                     f"{self.name}: property output_sizes has {len(self.output_sizes)} entries "
                     f"{self.output_sizes}, numberofoutports is {m}")
        self.require(all(s >= 1 for s in self.input_sizes),
                     f"{self.name}: property input_sizes must be >= 1 each, got {self.input_sizes}")
        self.require(all(s >= 1 for s in self.output_sizes),
                     f"{self.name}: property output_sizes must be >= 1 each, got {self.output_sizes}")
        slots = sum(self.output_sizes)
        self.require(len(self.output_positions) == slots,
                     f"{self.name}: property output_positions has {len(self.output_positions)} "
                     f"entries, output_sizes sum to {slots}")
        self.require(all(p in (0, 1) for p in self.output_positions),
                     f"{self.name}: property output_positions must hold only 0 and 1, got "
                     f"{self.output_positions}")
        used = sum(self.output_positions)
        self.require(used == sum(self.input_sizes),
                     f"{self.name}: property output_positions marks {used} slots used, the inputs "
                     f"(input_sizes {self.input_sizes}) carry {sum(self.input_sizes)} values")
        self._remove_dynamic_ports()
        self._inputs = [self.add_input(f"in{i + 1}", "doubles", event=True, size=s,
                                       doc=f"values for the next {s} used slots")
                        for i, s in enumerate(self.input_sizes)]
        self._outputs = [self.add_output(f"out{k + 1}", "AnalogMsg",
                                         doc=f"AnalogMsg of {s} values for a slave")
                         for k, s in enumerate(self.output_sizes)]
        self._used = np.flatnonzero(np.asarray(self.output_positions) == 1)
        self._used_list = self._used.tolist()
        self._values = [np.zeros(s) for s in self.input_sizes]
        self._floats = [[0.0] * s for s in self.input_sizes]
        return True

    def start_hook(self) -> bool:
        for port in self._inputs:
            self.require(port.connected(), f"{self.name}: input {port.name} is not connected "
                         f"(numberofinports is {self.numberofinports})")
        self._values = [np.zeros(s) for s in self.input_sizes]
        self._floats = [[0.0] * s for s in self.input_sizes]
        return True

    def update_hook(self) -> None:
        for i, port in enumerate(self._inputs):
            status, x = port.read()
            if status != NewData:
                continue
            size = self.input_sizes[i]
            try:
                x = np.asarray(x, dtype=float).ravel()
            except (TypeError, ValueError):
                x = np.zeros(0)  # not numbers: handled as a wrong size
            if x.size != size:
                self.report_once(f"size{i}", f"in{i + 1} delivered {x.size} values, "
                                 f"input_sizes says {size}: its outputs go to 0",
                                 until="configure")
                self._values[i] = np.zeros(size)
                self._floats[i] = [0.0] * size
                continue
            floats = x.tolist()
            if not all(map(math.isfinite, floats)):  # all_finite(x), on the list made anyway
                bad = ~np.isfinite(x)
                self.report_once(f"nan{i}", f"in{i + 1} delivered non-finite values "
                                 f"{list(x)}: those outputs go to 0", until="configure")
                x = np.where(bad, 0.0, x)
                floats = x.tolist()
            self._values[i] = x
            self._floats[i] = floats
        values = [v for floats in self._floats for v in floats]
        if len(values) == len(self._used_list) and sum(self.output_sizes) > self._used_list[-1]:
            self._write_floats(values)
        else:  # sizes changed while running: numpy's broadcasting (or its error) as before
            self._write(np.concatenate(self._values))

    def stop_hook(self) -> None:
        self._write(np.zeros(len(self._used)))

    def cleanup_hook(self) -> None:
        self._remove_dynamic_ports()

    def _write_floats(self, inputs: list[float]) -> None:
        """``_write`` of one float per used slot (all within output_sizes), without numpy's
        fancy indexing and slicing (microseconds a call on a handful of values)."""
        slots = [0.0] * sum(self.output_sizes)
        for j, v in zip(self._used_list, inputs):
            slots[j] = v
        start = 0
        for port, size in zip(self._outputs, self.output_sizes):
            port.write(AnalogMsg(np.array(slots[start:start + size], dtype=float)))  # the field is values
            start += size

    def _write(self, inputs: np.ndarray) -> None:
        slots = np.zeros(sum(self.output_sizes))
        slots[self._used] = inputs
        start = 0
        for port, size in zip(self._outputs, self.output_sizes):
            port.write(AnalogMsg(values=slots[start:start + size].copy()))
            start += size

    def _remove_dynamic_ports(self) -> None:
        for port in [*self._inputs, *self._outputs]:
            self.remove_port(port.name)
        self._inputs, self._outputs = [], []
