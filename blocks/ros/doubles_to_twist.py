"""ROS::DoublesToTwist: a [vx, vy, wz] vector as geometry_msgs/Twist."""
from __future__ import annotations

from deployer.core import Input, NewData, Output, TaskContext, component
from deployer.core.msgs import Twist, Vector3
from deployer.core.samples import conform


@component("ROS::DoublesToTwist")
class DoublesToTwist(TaskContext):
    """Pack [vx, vy, wz] into a Twist (linear.x, linear.y, angular.z; the rest zero).

    Bad data: ``in`` follows the library's rule for sizes (missing elements read as 0,
    extra ones are ignored, reported once); NaN and inf go into the Twist as they came (a
    ReadTwistMsg downstream ignores such a command), and a sample that is not a vector of
    numbers gives a Twist of NaN (reported once).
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
        vx, vy, wz = conform(self, "in", x, 3).tolist()  # the floats float(x[i]) gives, in one call
        # positional fields (a keyword costs ~0.1 us each): Twist(linear, angular)
        self.out.write(Twist(Vector3(vx, vy, 0.0), Vector3(0.0, 0.0, wz)))
