"""ROS::JointStateToDoubles: sensor_msgs/JointState -> pos_out, vel_out, eff_out."""
import logging
import math

import numpy as np
import pytest

from blocks.ros.joint_state_to_doubles import JointStateToDoubles
from deployer.core.errors import PropertyTypeError
from deployer.core.msgs import JointState
from deployer.testing import Harness


def js(pos=(), vel=(), eff=()) -> JointState:
    return JointState(name=["a", "b", "c"][:len(pos)], position=np.array(pos, float),
                      velocity=np.array(vel, float), effort=np.array(eff, float))


def test_splits_the_three_fields():
    h = Harness(JointStateToDoubles, {"vector_size": 3})
    h.feed("in", js([1, 2, 3], [4, 5, 6], [7, 8, 9]))
    h.step()
    np.testing.assert_array_equal(h.output("pos_out"), [1, 2, 3])
    np.testing.assert_array_equal(h.output("vel_out"), [4, 5, 6])
    np.testing.assert_array_equal(h.output("eff_out"), [7, 8, 9])


def test_empty_fields_are_not_written():
    h = Harness(JointStateToDoubles, {"vector_size": 2})
    h.feed("in", js([0.1, 0.2]))
    h.step()
    np.testing.assert_array_equal(h.output("pos_out"), [0.1, 0.2])
    assert h.outputs("vel_out") == [] and h.outputs("eff_out") == []


def test_sizes_are_data_and_nan_is_written_as_it_came(caplog):
    """The library's rule per field: extra entries ignored, missing ones read as 0,
    each field said once; NaN is written (never silent)."""
    h = Harness(JointStateToDoubles, {"vector_size": 2})
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for _ in range(3):
            h.feed("in", js([1, 2, 3], [4]))
            h.step()
        h.feed("in", js([math.nan, 2]))
        h.step()
    pos, vel = h.outputs("pos_out"), h.outputs("vel_out")
    assert [p.tolist() for p in pos[:3]] == [[1, 2]] * 3 and vel[0].tolist() == [4.0, 0.0]
    assert math.isnan(pos[3][0]) and pos[3][1] == 2.0
    msgs = [r.getMessage() for r in caplog.records]
    assert len(msgs) == 2
    assert msgs[0].startswith("uut: input in.position received 3 values where 2 are expected: the extra")
    assert msgs[1].startswith("uut: input in.velocity received 1 values where 2 are expected: the missing")


def test_a_sample_that_is_not_a_joint_state_writes_nothing_said_once(caplog):
    h = Harness(JointStateToDoubles, {"vector_size": 2})
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for _ in range(2):
            h.feed("in", 3.0)
            h.step()
    assert h.outputs("pos_out") == []
    msgs = [r.getMessage() for r in caplog.records]
    assert len(msgs) == 1 and msgs[0].startswith("uut: input in received a float, not a JointState")


def test_port_sizes_follow_vector_size_which_cannot_change_while_running():
    h = Harness(JointStateToDoubles, {"vector_size": 4})
    assert h.comp.port("pos_out").size == 4
    with pytest.raises(PropertyTypeError, match="vector_size cannot change while uut runs"):
        h.comp.property("vector_size").set(3)
    assert h.comp.vector_size == 4
    bad = Harness(JointStateToDoubles, {"vector_size": 0})
    assert not bad.configured
    assert bad.comp.last_error == "uut: property vector_size = 0 must be at least 1"
