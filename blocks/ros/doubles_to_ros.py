"""ROS::DoublesToROS: each element of a vector on its own std_msgs/Float64 port."""
from __future__ import annotations

import numpy as np

from deployer.core import Input, NewData, Property, TaskContext, component
from deployer.core.msgs import Float64


#: Upper bound on NumberOfDoublesInVector: more is a typo, not a vector.
MAX_OUTPUTS = 100


@component("ROS::DoublesToROS")
class DoublesToROS(TaskContext):
    """Publish element i of ``in`` as std_msgs/Float64 on ``out<i>`` (ports made at configure).

    A vector of the wrong size writes nothing; a NaN/inf element is not written (the
    others are); both are logged once.
    """

    NumberOfDoublesInVector = Property("int", 1, "elements of in, and number of out ports", unit="-")

    in_ = Input("doubles", name="in", event=True, size="NumberOfDoublesInVector", doc="the vector")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.outs: list = []

    def configure_hook(self) -> bool:
        n = self.NumberOfDoublesInVector
        self.require(1 <= n <= MAX_OUTPUTS, f"{self.name}: property NumberOfDoublesInVector must be in "
                     f"1..{MAX_OUTPUTS}, got {n}")
        if len(self.outs) != n:  # a re-configure with the same size keeps the connections
            self._remove_outputs()
            self.outs = [self.add_output(f"out{i + 1}", "std_msgs/Float64", doc=f"element {i + 1} of in")
                         for i in range(n)]
        return True

    def _remove_outputs(self) -> None:
        for port in self.outs:
            self.remove_port(port.name)
        self.outs = []

    def cleanup_hook(self) -> None:
        self._remove_outputs()

    def start_hook(self) -> bool:
        self.require(self.in_.connected(), f"{self.name}: input port 'in' is not connected")
        return True

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status != NewData:
            return
        x = np.asarray(x, dtype=float).ravel()
        if x.size != len(self.outs):
            self.report_once("size", f"input 'in' has {x.size} elements, "
                             f"NumberOfDoublesInVector is {len(self.outs)}; nothing written")
            return
        for value, port in zip(x, self.outs):
            if np.isfinite(value):
                port.write(Float64(float(value)))
            else:
                self.report_once(f"nan:{port.name}", f"element for {port.name} is {value}; "
                                 "not written")
