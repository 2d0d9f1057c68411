"""ROS::PublishOdometry: the base's odometry as nav_msgs/Odometry."""
from __future__ import annotations

import math

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.msgs import Odometry, Pose, Quaternion, Twist, Vector3
from deployer.core.samples import conform


@component("ROS::PublishOdometry")
class PublishOdometry(TaskContext):
    """Integrate the base's robot-frame displacement into a pose in the odometry frame.

    ``pos`` is [x, y, phi] as the base script computes it from the wheel positions (the
    pseudo-inverse kinematics applied to wheel angles): x and y are the integrals of the
    robot-frame velocities, phi the heading. Each sample's change (dx, dy) is rotated by
    the mid-step heading into the odometry frame. The pose starts at zero at start and
    on ``reset`` (true); the twist is the robot-frame velocity, d(pos)/dt on the engine
    clock.

    Bad data: ``pos`` follows the library's rule for sizes (missing elements read as 0,
    extra ones are ignored, reported once). A sample with a NaN or inf element (or not a
    vector of numbers) publishes an invalid Odometry, every pose and twist value NaN
    (reported once), and the pose integration does not take it in: the next good sample
    continues from the last good one.
    """

    base_link_frame = Property("string", "base_link", "child frame of the odometry (the robot)")
    odom_frame = Property("string", "odom", "frame the pose is expressed in")

    pos = Input("doubles", event=True, size=3, doc="[x, y, phi] (m, m, rad), robot-frame integrals")
    reset = Input("bool", doc="true: pose back to zero")
    odom = Output("nav_msgs/Odometry", doc="pose in odom_frame, twist in base_link_frame")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._clear()

    def _clear(self) -> None:
        self.x = self.y = self.phi = 0.0
        self._prev: list[float] | None = None  # the last good sample, [x, y, phi]
        self._prev_t = 0.0
        self._twist = (0.0, 0.0, 0.0)

    def start_hook(self) -> bool:
        self.require(self.pos.connected(), f"{self.name}: input port 'pos' is not connected")
        self._clear()
        return True

    def update_hook(self) -> None:
        rstatus, r = self.reset.read()
        if rstatus == NewData and r:
            self.x = self.y = self.phi = 0.0
            self._twist = (0.0, 0.0, 0.0)
            self._prev = None  # the next sample is the new origin
        status, p = self.pos.read()
        if status != NewData:
            return
        # On floats: numpy's element-wise - and / on 3 entries give the same bits as
        # Python's float operations, at a microsecond a call.
        p = conform(self, "pos", p, 3).tolist()
        if not (math.isfinite(p[0]) and math.isfinite(p[1]) and math.isfinite(p[2])):
            self.report_once("pos", f"pos {p} is not 3 finite values: the odometry written is NaN, "
                             "the pose continues from the last good sample")
            self.odom.write(self._invalid())
            return
        now = self.time()
        if self._prev is not None:
            px, py, pphi = self._prev
            dx, dy, dphi = p[0] - px, p[1] - py, p[2] - pphi
            mid = self.phi + 0.5 * dphi
            c, s = math.cos(mid), math.sin(mid)
            self.x += c * dx - s * dy
            self.y += s * dx + c * dy
            self.phi += dphi
            dt = now - self._prev_t
            if dt > 0:
                self._twist = (dx / dt, dy / dt, dphi / dt)
        self._prev, self._prev_t = p, now
        half = 0.5 * self.phi
        vx, vy, wz = self._twist
        # positional fields (a keyword costs ~0.1 us each): Odometry(frame_id,
        # child_frame_id, stamp, pose, twist), Pose(position, orientation),
        # Twist(linear, angular), Vector3(x, y, z), Quaternion(x, y, z, w)
        self.odom.write(Odometry(
            self.odom_frame, self.base_link_frame, now,
            Pose(Vector3(self.x, self.y, 0.0), Quaternion(0.0, 0.0, math.sin(half), math.cos(half))),
            Twist(Vector3(vx, vy, 0.0), Vector3(0.0, 0.0, wz))))

    def _invalid(self) -> Odometry:
        """An Odometry whose every pose and twist value is NaN (frames and stamp as ever)."""
        nan = math.nan
        return Odometry(self.odom_frame, self.base_link_frame, self.time(),
                        Pose(Vector3(nan, nan, nan), Quaternion(nan, nan, nan, nan)),
                        Twist(Vector3(nan, nan, nan), Vector3(nan, nan, nan)))
