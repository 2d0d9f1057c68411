"""ROS::DoublesToROS: element i of a vector on std_msgs/Float64 port out<i>."""
import logging
import math

import numpy as np

from blocks.ros.doubles_to_ros import DoublesToROS
from deployer.core import State
from deployer.core.msgs import Float64
from deployer.testing import Harness


def test_one_float64_port_per_element():
    h = Harness(DoublesToROS, {"NumberOfDoublesInVector": 3})
    assert [p for p in h.comp.ports if p.startswith("out")] == ["out1", "out2", "out3"]
    h.feed("in", np.array([1.5, -2.0, 0.25]))
    h.step()
    assert [h.output(f"out{i}") for i in (1, 2, 3)] == [Float64(1.5), Float64(-2.0), Float64(0.25)]


def test_nan_element_is_not_written_the_others_are(caplog):
    h = Harness(DoublesToROS, {"NumberOfDoublesInVector": 2})
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.feed("in", np.array([math.nan, 3.0]))
        h.step()
        h.feed("in", np.array([1.0, 2.0, 3.0]))
        h.step()
    assert h.outputs("out1") == [] and h.outputs("out2") == [Float64(3.0)]
    assert len(caplog.records) == 2


def test_reconfigure_keeps_or_rebuilds_ports():
    h = Harness(DoublesToROS, {"NumberOfDoublesInVector": 2})
    h.comp.stop()
    port = h.comp.port("out1")
    assert h.comp.configure()
    assert h.comp.port("out1") is port  # same size: same ports, connections kept
    h.comp.NumberOfDoublesInVector = 1
    assert h.comp.configure()
    assert "out2" not in h.comp.ports
    assert h.comp.cleanup()
    assert not any(p.startswith("out") for p in h.comp.ports)


def test_bad_size_refuses_configure():
    h = Harness(DoublesToROS, {"NumberOfDoublesInVector": 0})
    assert not h.configured and h.comp.state == State.PreOperational
    assert "uut" in h.comp.last_error and "NumberOfDoublesInVector" in h.comp.last_error
