"""ROS::DoublesToJointState: a vector of joint positions as sensor_msgs/JointState."""
from __future__ import annotations

from typing import Any

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.msgs import JointState
from deployer.core.samples import conform


def _not_empty(comp: Any, names: list[str]) -> str | None:
    """Rule of JointNames: one name per element of ``in``, so at least one."""
    return None if names else "is empty; it needs one name per element of 'in'"


@component("ROS::DoublesToJointState")
class DoublesToJointState(TaskContext):
    """Publish ``in`` as the positions of a JointState with the names ``JointNames``.

    Velocity and effort are left empty; the stamp is the engine time.

    Bad data: ``in`` follows the library's rule for sizes (one element per name; missing
    elements read as 0, extra ones are ignored, reported once); NaN and inf are published
    as they came, and a sample that is not a vector of numbers publishes NaN positions
    (reported once).
    """

    JointNames = Property("strings", [], "joint names, one per element of in", check=_not_empty,
                          structural=True)

    in_ = Input("doubles", name="in", event=True, size="n_joints", doc="joint positions (rad or m)")
    out = Output("sensor_msgs/JointState", doc="name = JointNames, position = in")

    @property
    def n_joints(self) -> int | None:
        """Size of ``in``: one per joint name (unknown while no names are set)."""
        return len(self.JointNames) or None

    def start_hook(self) -> bool:
        self.require(self.in_.connected(), f"{self.name}: input port 'in' is not connected")
        return True

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status != NewData:
            return
        names = self.JointNames
        self.out.write(JointState(name=list(names), position=conform(self, "in", x, len(names)),
                                  stamp=self.time()))
