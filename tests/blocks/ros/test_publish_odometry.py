"""ROS::PublishOdometry: robot-frame displacement integrated into a pose in the odom frame."""
import math

import numpy as np
import pytest

from blocks.ros.publish_odometry import PublishOdometry
from deployer.core.msgs import Odometry
from deployer.testing import Harness

DT = 0.001


def drive(h: Harness, vx: float, vy: float, wz: float, seconds: float, start=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Feed the robot-frame integrals of constant body velocities, one sample per tick;
    return the last sample fed."""
    p0 = np.array(start, dtype=float)
    for k in range(round(seconds / DT)):
        p = p0 + np.array([vx, vy, wz]) * DT * k
        h.feed("pos", p)
        h.step()
    return p


def yaw(o: Odometry) -> float:
    q = o.pose.orientation
    return 2.0 * math.atan2(q.z, q.w)


def test_frames_and_stamp():
    h = Harness(PublishOdometry, {"base_link_frame": "/sergio/base_link", "odom_frame": "/sergio/odom"})
    h.step(3)
    h.feed("pos", np.zeros(3))
    h.step()
    o = h.output("odom")
    assert (o.frame_id, o.child_frame_id) == ("/sergio/odom", "/sergio/base_link")
    assert o.stamp == pytest.approx(0.003)
    assert (o.pose.position.x, o.pose.position.y, yaw(o)) == (0.0, 0.0, 0.0)


def test_driving_an_arc_follows_the_circle():
    # forward at v while turning at w: a circle of radius v / w, started at the origin
    h = Harness(PublishOdometry)
    v, w, T = 0.5, 0.8, 2.0
    drive(h, v, 0.0, w, T + DT, start=(3.0, -1.0, 0.4))  # the origin of pos does not matter
    o = h.output("odom")
    t = T
    assert o.pose.position.x == pytest.approx(v / w * math.sin(w * t), abs=1e-6)
    assert o.pose.position.y == pytest.approx(v / w * (1 - math.cos(w * t)), abs=1e-6)
    assert yaw(o) == pytest.approx(w * t)
    assert o.twist.linear.x == pytest.approx(v) and o.twist.angular.z == pytest.approx(w)


def test_sideways_after_a_quarter_turn_moves_along_minus_x():
    h = Harness(PublishOdometry)
    end = drive(h, 0.0, 0.0, math.pi / 2, 1.0 + DT)  # turn 90 degrees on the spot
    drive(h, 0.0, 0.3, 0.0, 1.0 + DT, start=end)  # then drive "left" in the robot frame
    o = h.output("odom")
    assert o.pose.position.x == pytest.approx(-0.3, abs=1e-6)
    assert o.pose.position.y == pytest.approx(0.0, abs=1e-6)
    assert o.twist.linear.y == pytest.approx(0.3)


def test_reset_sets_the_pose_back_to_zero():
    h = Harness(PublishOdometry)
    end = drive(h, 0.4, 0.0, 0.0, 0.5)
    h.feed("reset", True)
    drive(h, 0.4, 0.0, 0.0, 0.25 + DT, start=end)
    assert h.output("odom").pose.position.x == pytest.approx(0.1)


def test_a_nan_sample_publishes_an_invalid_odometry_and_the_pose_continues(caplog):
    """Never silent: the bad sample gives an Odometry of NaN (said once); the
    integration does not take it in, so the next good sample continues the pose."""
    h = Harness(PublishOdometry)
    h.feed("pos", np.zeros(3))
    h.step()
    for bad in ([math.nan, 0.0, 0.0], [0.1, 0.0, math.inf]):
        h.feed("pos", np.array(bad))
        h.step()
        o = h.output("odom")
        assert math.isnan(o.pose.position.x) and math.isnan(o.pose.orientation.w)
        assert math.isnan(o.twist.linear.x) and math.isnan(o.twist.angular.z)
        assert o.frame_id == "odom" and o.stamp == pytest.approx(h.engine.now() - DT)
    h.feed("pos", np.array([0.2, 0.0, 0.0]))
    h.step()
    assert len(h.outputs("odom")) == 4
    assert h.output("odom").pose.position.x == pytest.approx(0.2)
    assert sum("pos" in r.getMessage() and "not 3 finite" in r.getMessage() for r in caplog.records) == 1


def test_a_short_sample_reads_zeros(caplog):
    h = Harness(PublishOdometry)
    h.feed("pos", np.zeros(3))
    h.step()
    h.feed("pos", np.array([0.3, 0.1]))  # phi reads 0
    h.step()
    o = h.output("odom")
    assert (o.pose.position.x, o.pose.position.y, yaw(o)) == pytest.approx((0.3, 0.1, 0.0))
    assert any(r.getMessage().startswith("uut: input pos received 2 values where 3 are expected")
               for r in caplog.records)


def test_start_needs_pos_connected():
    h = Harness(PublishOdometry, start=False)
    h.comp.pos.disconnect()
    assert not h.comp.start()
    assert "uut" in h.comp.last_error and "pos" in h.comp.last_error
