"""ROS::DoublesToROS: each element of a vector on its own std_msgs/Float64 port."""
from __future__ import annotations

from deployer.core import Input, NewData, Property, TaskContext, component
from deployer.core.msgs import Float64
from deployer.core.samples import conform


#: Upper bound on NumberOfDoublesInVector: more is a typo, not a vector.
MAX_OUTPUTS = 100


@component("ROS::DoublesToROS")
class DoublesToROS(TaskContext):
    """Publish element i of ``in`` as std_msgs/Float64 on ``out<i>`` (ports made at configure).

    Bad data: ``in`` follows the library's rule for sizes (missing elements read as 0,
    extra ones are ignored, reported once); NaN and inf are published as they came, and
    a sample that is not a vector of numbers publishes NaN on every port (reported once).
    """

    NumberOfDoublesInVector = Property("int", 1, "elements of in, and number of out ports", unit="-",
                                       min=1, max=MAX_OUTPUTS, structural=True)

    in_ = Input("doubles", name="in", event=True, size="NumberOfDoublesInVector", doc="the vector")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.outs: list = []

    def configure_hook(self) -> bool:
        # a re-configure keeps the ports it declares again, and their connections
        self.outs = [self.add_output(f"out{i + 1}", "std_msgs/Float64", doc=f"element {i + 1} of in")
                     for i in range(self.NumberOfDoublesInVector)]
        return True

    def cleanup_hook(self) -> None:
        self.outs = []   # the core removes the ports configure made

    def start_hook(self) -> bool:
        self.require(self.in_.connected(), f"{self.name}: input port 'in' is not connected")
        return True

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status != NewData:
            return
        for value, port in zip(conform(self, "in", x, len(self.outs)).tolist(), self.outs):
            port.write(Float64(value))
