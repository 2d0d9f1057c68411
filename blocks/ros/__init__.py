"""ROS-side converters: ROS messages <-> doubles, the base velocity reference, diagnostics."""
from . import (doubles_to_joint_state, doubles_to_ros, doubles_to_twist,  # noqa: F401
               joint_state_to_doubles, publish_odometry, read_twist_msg, ros_diagnostics)
