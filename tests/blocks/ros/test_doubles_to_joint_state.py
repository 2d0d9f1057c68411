"""ROS::DoublesToJointState: positions -> sensor_msgs/JointState named JointNames."""
import math

import numpy as np
import pytest

from blocks.ros.doubles_to_joint_state import DoublesToJointState
from deployer.core import OutputPort, connect
from deployer.core.errors import PropertyTypeError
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


def test_in_size_follows_joint_names_and_sizes_are_data(caplog):
    """RTT checks the type of a connection, not the size: a 2-vector connects (with a
    warning), and its missing third position reads as 0, said once."""
    h = Harness(DoublesToJointState, {"JointNames": NAMES})
    assert h.comp.port("in").size == 3
    wrong = OutputPort("x", "doubles", h.driver, size=2)
    h.comp.port("in").disconnect()
    connect(wrong, h.comp.port("in"))
    for _ in range(2):
        wrong.write(np.array([0.1, 0.2]))
        h.step()
    np.testing.assert_array_equal(h.output("out").position, [0.1, 0.2, 0.0])
    msgs = [r.getMessage() for r in caplog.records if "values where 3 are expected" in r.getMessage()]
    assert len(msgs) == 1 and msgs[0].startswith("uut: input in received 2 values where 3 are expected")


def test_nan_is_published_as_it_came():
    h = Harness(DoublesToJointState, {"JointNames": NAMES})
    h.feed("in", np.array([0.1, math.inf, math.nan]))
    h.step()
    p = h.output("out").position
    assert p[0] == 0.1 and math.isinf(p[1]) and math.isnan(p[2])


def test_configure_needs_joint_names_which_cannot_change_while_running():
    h = Harness(DoublesToJointState)
    assert not h.configured
    assert h.comp.last_error == "uut: property JointNames is empty; it needs one name per element of 'in'"
    h = Harness(DoublesToJointState, {"JointNames": NAMES})
    with pytest.raises(PropertyTypeError, match="JointNames cannot change while uut runs"):
        h.comp.property("JointNames").set(["a", "b"])
    assert h.comp.JointNames == NAMES
