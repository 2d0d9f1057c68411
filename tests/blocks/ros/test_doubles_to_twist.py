"""ROS::DoublesToTwist: [vx, vy, wz] -> geometry_msgs/Twist."""
import logging
import math

import numpy as np

from blocks.ros.doubles_to_twist import DoublesToTwist
from deployer.core.msgs import Twist
from deployer.testing import Harness


def test_packs_vx_vy_wz():
    h = Harness(DoublesToTwist)
    h.feed("in", np.array([0.5, -0.2, 1.5]))
    h.step()
    t = h.output("out")
    assert isinstance(t, Twist)
    assert (t.linear.x, t.linear.y, t.linear.z) == (0.5, -0.2, 0.0)
    assert (t.angular.x, t.angular.y, t.angular.z) == (0.0, 0.0, 1.5)


def test_bad_samples_write_nothing_and_log_once(caplog):
    h = Harness(DoublesToTwist)
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.feed("in", np.array([math.nan, 0.0, 0.0]))
        h.step()
        h.feed("in", np.array([1.0, 2.0]))
        h.step()
    assert h.outputs("out") == []
    assert len([r for r in caplog.records if "uut" in r.getMessage()]) == 1


def test_start_needs_in_connected():
    h = Harness(DoublesToTwist, start=False)
    h.comp.port("in").disconnect()
    assert not h.comp.start()
    assert "uut" in h.comp.last_error and "'in'" in h.comp.last_error
