"""ROS::DoublesToTwist: a [vx, vy, wz] vector as geometry_msgs/Twist."""
from __future__ import annotations

import numpy as np

from deployer.core import Input, NewData, Output, TaskContext, component
from deployer.core.msgs import Twist, Vector3
from deployer.core.types import all_finite


@component("ROS::DoublesToTwist")
class DoublesToTwist(TaskContext):
    """Pack [vx, vy, wz] into a Twist (linear.x, linear.y, angular.z; the rest zero).

    A sample of the wrong size or with NaN/inf writes nothing (logged once).
    """

    in_ = Input("doubles", name="in", event=True, size=3, doc="[vx, vy, wz] (m/s, m/s, rad/s)")
    out = Output("geometry_msgs/Twist", doc="the same velocities as a Twist")

    def start_hook(self) -> bool:
        self.require(self.in_.connected(), f"{self.name}: input port 'in' is not connected")
        return True

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status != NewData:
            return
        x = np.asarray(x, dtype=float)
        if x.shape != (3,) or not all_finite(x):
            self.report_once("in", f"input 'in' {x.tolist()} is not 3 finite values; "
                             "nothing written")
            return
        vx, vy, wz = x.tolist()  # the floats float(x[i]) gives, in one call
        # positional fields (a keyword costs ~0.1 us each): Twist(linear, angular)
        self.out.write(Twist(Vector3(vx, vy, 0.0), Vector3(0.0, 0.0, wz)))
