"""SOEM::AnalogOutsGeneric: vectors of doubles routed into the used slots of AnalogMsg outputs."""
from __future__ import annotations

import math

import numpy as np

from deployer.core import NewData, Property, TaskContext, component
from deployer.core.msgs import AnalogMsg
from deployer.core.samples import conform


def _positions(comp: TaskContext, value: list[int]) -> str | None:
    slots, carried = sum(comp.output_sizes), sum(comp.input_sizes)
    if len(value) != slots:
        return (f"has {len(value)} entr{'y' if len(value) == 1 else 'ies'}, output_sizes "
                f"{list(comp.output_sizes)} sum to {slots}")
    used = sum(value)
    if used != carried:
        return (f"marks {used} slots used, the inputs (input_sizes {list(comp.input_sizes)}) "
                f"carry {carried} values")
    return None


@component("SOEM::AnalogOutsGeneric")
class AnalogOutsGeneric(TaskContext):
    """Route N input vectors into M AnalogMsg outputs (the slaves' analog outputs).

    The outputs' slots, ``output_sizes`` of them per output and taken in order, are
    marked used (1) or unused (0) by ``output_positions``; the inputs' elements,
    concatenated in order, fill the used slots in order; unused slots are 0. Every
    update writes every output with the latest value of each input. Every property
    shapes the ports or the routing, so configure checks them all and none can change
    while running. Stop writes zeros.

    Bad data: an input's size follows the library's rule (missing elements read as 0,
    extra ones are ignored, reported once: deployer/core/samples.py). This is the last
    component before the hardware, whose drivers turn each value into an integer: a NaN
    or infinite command (or an unreadable sample) is never sent, its slots carry 0 (no
    current) until a finite value arrives, reported once. The Safety upstream trips on
    the same NaN effort.
    """

    numberofinports = Property("int", 1, "number of input ports in1..inN", min=1, structural=True)
    numberofoutports = Property("int", 1, "number of AnalogMsg output ports out1..outM", min=1,
                                structural=True)
    input_sizes = Property("ints", [], "size of each input vector (numberofinports entries)",
                           size="numberofinports", min=1, structural=True)
    output_sizes = Property("ints", [], "number of values of each output message "
                            "(numberofoutports entries)", size="numberofoutports", min=1, structural=True)
    output_positions = Property("ints", [], "per output slot, over all outputs in order: 1 used, "
                                "0 unused; the used count equals the total input size",
                                min=0, max=1, check=_positions, structural=True)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._inputs: list = []
        self._outputs: list = []
        self._sizes: list[int] = []
        self._out_sizes: list[int] = []
        self._floats: list[list[float]] = []  # the latest value of each input, as floats
        self._used: list[int] = []  # the used slots, over all outputs

    def configure_hook(self) -> bool:
        # the core checked every (structural) property; keep what the ports are made of
        self._sizes, self._out_sizes = list(self.input_sizes), list(self.output_sizes)
        self._inputs = [self.add_input(f"in{i + 1}", "doubles", event=True, size=s,
                                       doc=f"values for the next {s} used slots")
                        for i, s in enumerate(self._sizes)]
        self._outputs = [self.add_output(f"out{k + 1}", "AnalogMsg",
                                         doc=f"AnalogMsg of {s} values for a slave")
                         for k, s in enumerate(self._out_sizes)]
        self._used = [j for j, p in enumerate(self.output_positions) if p == 1]
        self._floats = [[0.0] * s for s in self._sizes]
        return True

    def start_hook(self) -> bool:
        for port in self._inputs:
            self.require(port.connected(), f"{self.name}: input {port.name} is not connected "
                         f"(numberofinports is {len(self._inputs)})")
        self._floats = [[0.0] * s for s in self._sizes]
        return True

    def update_hook(self) -> None:
        for i, port in enumerate(self._inputs):
            status, x = port.read()
            if status != NewData:
                continue
            floats = conform(self, port.name, x, self._sizes[i]).tolist()
            if not all(map(math.isfinite, floats)):
                self.report_once(f"{port.name}:nan", f"input {port.name} received {floats}: the "
                                 "non-finite values are not sent to the hardware, their slots carry 0")
                floats = [v if math.isfinite(v) else 0.0 for v in floats]
            self._floats[i] = floats
        self._write([v for floats in self._floats for v in floats])

    def stop_hook(self) -> None:
        self._write([0.0] * len(self._used))

    def cleanup_hook(self) -> None:
        self._inputs, self._outputs = [], []   # the core removes the ports configure made

    def _write(self, inputs: list[float]) -> None:
        """One AnalogMsg per output, ``inputs`` (one float per used slot) in the used slots."""
        slots = [0.0] * sum(self._out_sizes)
        for j, v in zip(self._used, inputs):
            slots[j] = v
        start = 0
        for port, size in zip(self._outputs, self._out_sizes):
            port.write(AnalogMsg(np.array(slots[start:start + size], dtype=float)))  # the field is values
            start += size
