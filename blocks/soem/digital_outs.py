"""SOEM::DigitalOuts: boolean inputs latched into a DigitalMsg for a digital output slave."""
from __future__ import annotations

from deployer.core import NewData, Output, Property, TaskContext, component
from deployer.core.msgs import DigitalMsg

MAX_BITS = 8
#: Nothing is written for this long after start (the slave's lines keep their state
#: while the rest of the deployment comes up).
HOLD_OFF_S = 1.0


@component("SOEM::DigitalOuts")
class DigitalOuts(TaskContext):
    """Latch N boolean inputs into one DigitalMsg of N lines.

    Each line keeps its last value until new data arrives on its input (all start
    false). Nothing is written during the first second after start (engine clock);
    from then on every update writes the message. Event-driven, it wakes itself up at
    the end of that second, so inputs written once during it still reach the slave.
    Stop writes nothing: the slave keeps its lines. ``number_of_bits`` makes the inputs,
    so it cannot change while running. The inputs are booleans (RTT checks the type), so
    there is no bad data to handle: every sample is a line's value.
    """

    number_of_bits = Property("int", 2, "number of lines, inputs in1..inN (1..8)", min=1, max=MAX_BITS,
                              structural=True)

    digital_out = Output("DigitalMsg", doc="the latched lines")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._inputs: list = []
        self._bits: list[bool] = []
        self._t_start = 0.0

    def configure_hook(self) -> bool:
        n = self.number_of_bits
        self._inputs = [self.add_input(f"in{i}", "bool", event=True, doc=f"line {i}")
                        for i in range(1, n + 1)]
        self._bits = [False] * n
        return True

    def start_hook(self) -> bool:
        self._t_start = self.time()
        if self.engine is not None and self.period() == 0.0:
            self.engine.at(self._t_start + HOLD_OFF_S, self.operation("trigger"))
        return True

    def update_hook(self) -> None:
        for i, port in enumerate(self._inputs):
            status, value = port.read()
            if status == NewData:
                self._bits[i] = bool(value)
        if self.time() - self._t_start >= HOLD_OFF_S - 1e-9:
            self.digital_out.write(DigitalMsg(values=list(self._bits)))

    def cleanup_hook(self) -> None:
        self._inputs = []   # the core removes the ports configure made
