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


def test_bad_samples_give_a_twist_of_what_came_said_once(caplog):
    """NaN goes into the Twist (a ReadTwistMsg downstream ignores such a command); a
    short vector's missing elements read as 0; an unreadable sample gives NaN."""
    h = Harness(DoublesToTwist)
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.feed("in", np.array([math.nan, 0.0, 0.0]))
        h.step()
        h.feed("in", np.array([1.0, 2.0]))
        h.step()
        h.feed("in", {"not": "a vector"})
        h.step()
    first, short, junk = h.outputs("out")
    assert math.isnan(first.linear.x) and first.linear.y == 0.0
    assert (short.linear.x, short.linear.y, short.angular.z) == (1.0, 2.0, 0.0)
    assert all(math.isnan(v) for v in (junk.linear.x, junk.linear.y, junk.angular.z))
    msgs = [r.getMessage() for r in caplog.records if "uut" in r.getMessage()]
    assert len(msgs) == 2
    assert msgs[0].startswith("uut: input in received 2 values where 3 are expected: the missing")
    assert msgs[1].startswith("uut: input in received dict, not 3 doubles: it reads as NaN")


def test_start_needs_in_connected():
    h = Harness(DoublesToTwist, start=False)
    h.comp.port("in").disconnect()
    assert not h.comp.start()
    assert "uut" in h.comp.last_error and "'in'" in h.comp.last_error
