"""ROS::JointStateToDoubles: sensor_msgs/JointState -> pos_out, vel_out, eff_out."""
import logging
import math

import numpy as np

from blocks.ros.joint_state_to_doubles import JointStateToDoubles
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


def test_wrong_size_and_nan_are_not_written_and_logged_once(caplog):
    h = Harness(JointStateToDoubles, {"vector_size": 2})
    h.feed("in", js([1, 2]))
    h.step()
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for _ in range(3):
            h.feed("in", js([1, 2, 3]))
            h.step()
        h.feed("in", js([math.nan, 2]))
        h.step()
    np.testing.assert_array_equal(h.output("pos_out"), [1, 2])  # the last good one holds
    msgs = [r.getMessage() for r in caplog.records]
    assert sum("3 entries" in m for m in msgs) == 1
    assert sum("not finite" in m for m in msgs) == 1


def test_port_sizes_follow_vector_size_and_start_checks():
    h = Harness(JointStateToDoubles, {"vector_size": 4})
    assert h.comp.port("pos_out").size == 4
    bad = Harness(JointStateToDoubles, {"vector_size": 0})
    assert not bad.started
    assert all(w in bad.comp.last_error for w in ("uut", "vector_size", "0"))
