"""The Beckhoff EL2008 8-bit digital output terminal; on SERGIO it powers the torso brakes.

Input port ``bits`` (DigitalMsg, 8 lines). The brakes are fail-safe: they hold when
their coil is unpowered (thesis 3.7: "brakes hold the torso when the loop is off"), so a
true bit releases its brake and a false, missing or never-written bit engages it.
"""
from __future__ import annotations

from typing import Any

from .faults import FaultState
from .slave import Actuation, SimSlave, message_values, read_latest
from .spec import EL2008Spec, TargetSpec


class EL2008(SimSlave):
    """A simulated EL2008 whose bits power the brakes named in its spec."""

    def __init__(self, spec: EL2008Spec, targets: dict[str, TargetSpec]) -> None:
        super().__init__(spec.name)
        self.spec = spec
        self.targets = targets
        self.outputs = (False,) * spec.n_bits  # what the terminal drives now
        # (bit, target, plant, motor) per brake, resolved once
        self._brakes = [(bit, target, targets[target].plant, targets[target].motor) for bit, target in spec.brakes]

    def bind(self, service: Any) -> None:
        super().bind(service)
        self.in_bits = service.add_input("bits", "DigitalMsg",
                                         doc=f"{self.spec.n_bits} digital outputs; a brake's bit true releases it")

    def initial_record(self) -> tuple:
        return (False,) * self.spec.n_bits

    def read(self) -> tuple:
        msg = read_latest(self.in_bits)
        vals = message_values(msg)
        if len(vals) > self.spec.n_bits:
            self.complain_once("bits:size", f"bits: {len(vals)} values for {self.spec.n_bits} outputs; "
                                            "the extra ones are ignored")
        return tuple([bool(vals[i]) if i < len(vals) else False for i in range(self.spec.n_bits)])

    def apply(self, record: tuple, fs: FaultState, act: Actuation) -> None:
        self.outputs = record
        for bit, target, plant, motor in self._brakes:
            engaged = act.power_cut or not record[bit]
            if fs.any and fs.has("brake_released", target):
                engaged = False
            brakes = act.brakes.get(plant)
            if brakes is not None:
                brakes[motor] = engaged


def brake_plants(spec: EL2008Spec, targets: dict[str, TargetSpec]) -> set[str]:
    """The plants whose brakes this terminal drives."""
    return {targets[t].plant for _, t in spec.brakes}

