"""ROS::DoublesToJointState: positions -> sensor_msgs/JointState named JointNames."""
import math

import numpy as np
import pytest

from blocks.ros.doubles_to_joint_state import DoublesToJointState
from deployer.core import ConnectionError_, OutputPort, connect
from deployer.core.msgs import JointState
from deployer.testing import Harness

NAMES = ["ankle", "knee", "hip"]


def test_positions_and_names_stamped_on_the_engine_clock():
    h = Harness(DoublesToJointState, {"JointNames": NAMES})
    h.step(4)
    h.feed("in", np.array([0.1, 0.2, 0.3]))
    h.step()
    js = h.output("out")
    assert isinstance(js, JointState)
    assert js.name == NAMES
    np.testing.assert_array_equal(js.position, [0.1, 0.2, 0.3])
    assert js.velocity.size == 0 and js.effort.size == 0
    assert js.stamp == pytest.approx(0.004)


def test_in_size_follows_joint_names():
    h = Harness(DoublesToJointState, {"JointNames": NAMES})
    assert h.comp.port("in").size == 3
    wrong = OutputPort("x", "doubles", h.driver, size=2)
    with pytest.raises(ConnectionError_):
        connect(wrong, h.comp.port("in"))


def test_bad_samples_write_nothing():
    h = Harness(DoublesToJointState, {"JointNames": NAMES})
    h.feed("in", np.array([0.1, math.inf, 0.3]))
    h.step()
    h.feed("in", np.array([0.1, 0.2]))
    h.step()
    assert h.outputs("out") == []


def test_start_needs_joint_names():
    h = Harness(DoublesToJointState)
    assert not h.started
    assert "uut" in h.comp.last_error and "JointNames" in h.comp.last_error
