"""ROS::JointStateToDoubles: a sensor_msgs/JointState split into position, velocity, effort."""
from __future__ import annotations

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.types import all_finite


@component("ROS::JointStateToDoubles")
class JointStateToDoubles(TaskContext):
    """Split a JointState into three vectors of ``vector_size`` doubles.

    A field left empty (ROS senders often fill only ``position``) is not written; a field
    of another length, or with NaN/inf, is not written either and is logged once, so the
    readers keep the last good value.
    """

    vector_size = Property("int", 1, "number of joints", unit="-")

    in_ = Input("sensor_msgs/JointState", name="in", event=True, doc="joint state from ROS")
    pos_out = Output("doubles", size="vector_size", doc="positions (rad or m)")
    vel_out = Output("doubles", size="vector_size", doc="velocities (rad/s or m/s)")
    eff_out = Output("doubles", size="vector_size", doc="efforts (Nm or N)")

    def start_hook(self) -> bool:
        self.require(self.vector_size >= 1,
                     f"{self.name}: property vector_size must be >= 1, got {self.vector_size}")
        self.require(self.in_.connected(), f"{self.name}: input port 'in' is not connected")
        return True

    def update_hook(self) -> None:
        status, msg = self.in_.read()
        if status != NewData:
            return
        # one statement per port, so the fused schedule inlines the writes
        values = self._field(msg, "position")
        if values is not None:
            self.pos_out.write(values.copy())
        values = self._field(msg, "velocity")
        if values is not None:
            self.vel_out.write(values.copy())
        values = self._field(msg, "effort")
        if values is not None:
            self.eff_out.write(values.copy())

    def _field(self, msg: object, field: str) -> np.ndarray | None:
        """The field as doubles if it is to be written: not empty, vector_size finite values."""
        values = np.asarray(getattr(msg, field, []), dtype=float).ravel()
        if values.size == 0:
            return None
        if values.size != self.vector_size:
            self.report_once(f"size:{field}", f"JointState.{field} has {values.size} "
                             f"entries, vector_size is {self.vector_size}; not written")
            return None
        if not all_finite(values):
            self.report_once(f"nan:{field}", f"JointState.{field} {values.tolist()} is "
                             "not finite; not written")
            return None
        return values
