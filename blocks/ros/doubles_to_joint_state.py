"""ROS::DoublesToJointState: a vector of joint positions as sensor_msgs/JointState."""
from __future__ import annotations

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.msgs import JointState
from deployer.core.types import all_finite


@component("ROS::DoublesToJointState")
class DoublesToJointState(TaskContext):
    """Publish ``in`` as the positions of a JointState with the names ``JointNames``.

    Velocity and effort are left empty; the stamp is the engine time. A sample of the wrong size or with NaN/inf writes nothing (logged once).
    """

    JointNames = Property("strings", [], "joint names, one per element of in")

    in_ = Input("doubles", name="in", event=True, size="n_joints", doc="joint positions (rad or m)")
    out = Output("sensor_msgs/JointState", doc="name = JointNames, position = in")

    @property
    def n_joints(self) -> int | None:
        """Size of ``in``: one per joint name (unknown while no names are set)."""
        return len(self.JointNames) or None

    def start_hook(self) -> bool:
        self.require(len(self.JointNames) >= 1,
                     f"{self.name}: property JointNames is empty; it needs one name per element of 'in'")
        self.require(self.in_.connected(), f"{self.name}: input port 'in' is not connected")
        return True

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status != NewData:
            return
        x = np.asarray(x, dtype=float).ravel()
        n = len(self.JointNames)
        if x.size != n or not all_finite(x):
            self.report_once("in", f"input 'in' {x.tolist()} is not {n} finite values "
                             f"(JointNames {self.JointNames}); nothing written")
            return
        self.out.write(JointState(name=list(self.JointNames), position=x.copy(), stamp=self.time()))
