"""ROS::JointStateToDoubles: a sensor_msgs/JointState split into position, velocity, effort."""
from __future__ import annotations

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.samples import conform


@component("ROS::JointStateToDoubles")
class JointStateToDoubles(TaskContext):
    """Split a JointState into three vectors of ``vector_size`` doubles.

    A field left empty (ROS senders often fill only ``position``) carries nothing and is
    not written, like a port without data.

    Bad data: each non-empty field follows the library's rule for sizes (missing elements
    read as 0, extra ones are ignored, reported once); NaN and inf are written as they
    came, so whatever reads them sees the fault; a field that is not a vector of numbers
    writes NaN (reported once). A sample without the JointState fields writes nothing and
    is reported once.
    """

    vector_size = Property("int", 1, "number of joints", unit="-", min=1, structural=True)

    in_ = Input("sensor_msgs/JointState", name="in", event=True, doc="joint state from ROS")
    pos_out = Output("doubles", size="vector_size", doc="positions (rad or m)")
    vel_out = Output("doubles", size="vector_size", doc="velocities (rad/s or m/s)")
    eff_out = Output("doubles", size="vector_size", doc="efforts (Nm or N)")

    def start_hook(self) -> bool:
        self.require(self.in_.connected(), f"{self.name}: input port 'in' is not connected")
        return True

    def update_hook(self) -> None:
        status, msg = self.in_.read()
        if status != NewData:
            return
        if not all(hasattr(msg, f) for f in ("position", "velocity", "effort")):
            self.report_once("type", f"input in received a {type(msg).__name__}, not a JointState; "
                             "nothing written")
            return
        # one statement per port, so the fused schedule inlines the writes
        values = self._field(msg.position, "position")
        if values is not None:
            self.pos_out.write(values)
        values = self._field(msg.velocity, "velocity")
        if values is not None:
            self.vel_out.write(values)
        values = self._field(msg.effort, "effort")
        if values is not None:
            self.eff_out.write(values)

    def _field(self, values: object, field: str) -> np.ndarray | None:
        """The field as ``vector_size`` doubles (the library's rule), None if it is empty."""
        if hasattr(values, "__len__") and len(values) == 0:  # type: ignore[arg-type]
            return None
        return conform(self, f"in.{field}", values, self.vector_size)
