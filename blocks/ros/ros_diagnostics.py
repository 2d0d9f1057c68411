"""ROS::RosDiagnostics: vectors and flags of a subsystem as one diagnostic_msgs/DiagnosticArray."""
from __future__ import annotations

import logging

import numpy as np

from deployer.core import Output, Property, TaskContext, component
from deployer.core.msgs import DiagnosticArray, DiagnosticStatus, KeyValue
from deployer.core.ports import NoData

log = logging.getLogger("deployer")

#: DiagnosticStatus levels (diagnostic_msgs).
OK, WARN, ERROR, STALE = 0, 1, 2, 3
#: Upper bound on each port count: more is a typo.
MAX_PORTS = 50


@component("ROS::RosDiagnostics")
class RosDiagnostics(TaskContext):
    """Publish every ``vec<i>`` and ``bool<j>`` input as one DiagnosticStatus, every period.

    The status is named ``statusname``; the keys are the ``vecname<i>`` / ``boolname<j>``
    properties (made at configure); the values are text: vectors as space-separated
    numbers, flags as ``true``/``false``, an input that delivered nothing as ``no data``.
    The level is OK (0), or STALE (3) while any input has delivered nothing. Give it a
    periodic activity (1 Hz is plenty).

    Bad data: a vector is shown as it came, NaN and inf included (its size is whatever
    arrived: the status reports, it computes nothing); a sample that is not a vector of
    numbers shows as ``unreadable <type>`` and sets the level to ERROR (2).
    """

    statusname = Property("string", "", "name of the DiagnosticStatus")
    NumberOfVectorPorts = Property("int", 0, "number of doubles inputs vec1..", unit="-", min=0,
                                   max=MAX_PORTS, structural=True)
    NumberOfBoolPorts = Property("int", 0, "number of bool inputs bool1..", unit="-", min=0,
                                 max=MAX_PORTS, structural=True)

    diagnostics = Output("diagnostic_msgs/DiagnosticArray", doc="one status with a value per input")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.vec_ports: list = []
        self.bool_ports: list = []

    def configure_hook(self) -> bool:
        # a re-configure keeps the names and ports it declares again (and their connections)
        self.vec_ports, self.bool_ports = [], []
        for i in range(1, self.NumberOfVectorPorts + 1):
            self.add_property(f"vecname{i}", "string", f"vec{i}", f"key of input vec{i}")
            self.vec_ports.append(self.add_input(f"vec{i}", "doubles", doc=f"vector reported as vecname{i}"))
        for i in range(1, self.NumberOfBoolPorts + 1):
            self.add_property(f"boolname{i}", "string", f"bool{i}", f"key of input bool{i}")
            self.bool_ports.append(self.add_input(f"bool{i}", "bool", doc=f"flag reported as boolname{i}"))
        return True

    def cleanup_hook(self) -> None:
        self.vec_ports, self.bool_ports = [], []   # the core removes what configure made

    def start_hook(self) -> bool:
        if self.period() <= 0:
            log.warning("%s: non-periodic: publishes only when triggered", self.name)
        return True

    def update_hook(self) -> None:
        values: list[KeyValue] = []
        stale: list[str] = []
        unreadable: list[str] = []
        for i, port in enumerate(self.vec_ports, start=1):
            key = getattr(self, f"vecname{i}")
            status, v = port.read()
            if status == NoData:
                stale.append(key)
                values.append(KeyValue(key, "no data"))
                continue
            try:
                text = " ".join(f"{x:.6g}" for x in np.asarray(v, dtype=float).ravel())
            except (TypeError, ValueError):
                unreadable.append(key)
                text = f"unreadable {type(v).__name__}"
                self.report_once(f"{port.name}:type", f"input {port.name} received a "
                                 f"{type(v).__name__}, not a vector of doubles", logging.ERROR)
            values.append(KeyValue(key, text))
        for i, port in enumerate(self.bool_ports, start=1):
            key = getattr(self, f"boolname{i}")
            status, b = port.read()
            if status == NoData:
                stale.append(key)
                values.append(KeyValue(key, "no data"))
            else:
                values.append(KeyValue(key, "true" if b else "false"))
        if unreadable:
            level, message = ERROR, "unreadable data from " + ", ".join(unreadable)
        elif stale:
            level, message = STALE, "no data from " + ", ".join(stale)
        else:
            level, message = OK, "OK"
        status_msg = DiagnosticStatus(level=level, name=self.statusname or self.name, message=message,
                                      hardware_id=self.name, values=values)
        self.diagnostics.write(DiagnosticArray(status=[status_msg], stamp=self.time()))
