"""Message types carried on ports: the RTT/ROS/TU-e typekit, as plain dataclasses.

Doubles travel as 1-D numpy float arrays. A written sample is shared with every
reader (no copy, for speed): a component must write a fresh object each time and
never mutate a sample after writing it or after reading it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _floats() -> np.ndarray:
    return np.zeros(0)


@dataclass
class EncoderMsg:
    """A 16-bit encoder counter as an EtherCAT slave reports it."""
    value: int = 0


@dataclass
class AnalogMsg:
    """A vector of analog values (TU/e SOEM drivers)."""
    values: np.ndarray = field(default_factory=_floats)


@dataclass
class DigitalMsg:
    """A vector of digital lines (TU/e SOEM drivers)."""
    values: list = field(default_factory=list)


@dataclass
class Bool:
    """std_msgs/Bool."""
    data: bool = False


@dataclass
class Float64:
    """std_msgs/Float64."""
    data: float = 0.0


@dataclass
class Float32:
    """std_msgs/Float32."""
    data: float = 0.0


@dataclass
class Float32MultiArray:
    """std_msgs/Float32MultiArray (layout omitted: SERGIO's scripts never set it)."""
    data: np.ndarray = field(default_factory=_floats)


@dataclass
class UInt8MultiArray:
    """std_msgs/UInt8MultiArray."""
    data: list = field(default_factory=list)


@dataclass
class Vector3:
    """geometry_msgs/Vector3."""
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0


@dataclass
class Twist:
    """geometry_msgs/Twist."""
    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@dataclass
class Quaternion:
    """geometry_msgs/Quaternion."""
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    w: float = 1.0


@dataclass
class Pose:
    """geometry_msgs/Pose."""
    position: Vector3 = field(default_factory=Vector3)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass
class Odometry:
    """nav_msgs/Odometry (covariances omitted)."""
    frame_id: str = ""
    child_frame_id: str = ""
    stamp: float = 0.0
    pose: Pose = field(default_factory=Pose)
    twist: Twist = field(default_factory=Twist)


@dataclass
class JointState:
    """sensor_msgs/JointState."""
    name: list = field(default_factory=list)
    position: np.ndarray = field(default_factory=_floats)
    velocity: np.ndarray = field(default_factory=_floats)
    effort: np.ndarray = field(default_factory=_floats)
    stamp: float = 0.0


@dataclass
class KeyValue:
    """diagnostic_msgs/KeyValue."""
    key: str = ""
    value: str = ""


@dataclass
class DiagnosticStatus:
    """diagnostic_msgs/DiagnosticStatus."""
    level: int = 0
    name: str = ""
    message: str = ""
    hardware_id: str = ""
    values: list = field(default_factory=list)


@dataclass
class DiagnosticArray:
    """diagnostic_msgs/DiagnosticArray."""
    status: list = field(default_factory=list)
    stamp: float = 0.0
