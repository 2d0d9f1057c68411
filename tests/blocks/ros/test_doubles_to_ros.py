"""ROS::DoublesToROS: element i of a vector on std_msgs/Float64 port out<i>."""
import logging
import math

import numpy as np
import pytest

from blocks.ros.doubles_to_ros import DoublesToROS
from deployer.core import State
from deployer.core.errors import PropertyTypeError
from deployer.core.msgs import Float64
from deployer.testing import Harness


def test_one_float64_port_per_element():
    h = Harness(DoublesToROS, {"NumberOfDoublesInVector": 3})
    assert [p for p in h.comp.ports if p.startswith("out")] == ["out1", "out2", "out3"]
    h.feed("in", np.array([1.5, -2.0, 0.25]))
    h.step()
    assert [h.output(f"out{i}") for i in (1, 2, 3)] == [Float64(1.5), Float64(-2.0), Float64(0.25)]


def test_nan_is_published_and_sizes_are_data(caplog):
    """Never silent: NaN goes out as it came; a longer vector's extra elements are
    ignored and a shorter one's missing elements read as 0, said once."""
    h = Harness(DoublesToROS, {"NumberOfDoublesInVector": 2})
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.feed("in", np.array([math.nan, 3.0]))
        h.step()
        h.feed("in", np.array([1.0, 2.0, 3.0]))
        h.step()
        h.feed("in", np.array([4.0]))
        h.step()
    assert math.isnan(h.outputs("out1")[0].data)
    assert h.outputs("out1")[1:] == [Float64(1.0), Float64(4.0)]
    assert h.outputs("out2") == [Float64(3.0), Float64(2.0), Float64(0.0)]
    msgs = [r.getMessage() for r in caplog.records]
    assert len(msgs) == 1 and msgs[0].startswith("uut: input in received 3 values where 2 are expected")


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
    assert h.comp.last_error == "uut: property NumberOfDoublesInVector = 0 must be at least 1"
    h = Harness(DoublesToROS, {"NumberOfDoublesInVector": 101})
    assert h.comp.last_error == "uut: property NumberOfDoublesInVector = 101 must be at most 100"


def test_the_size_cannot_change_while_running():
    h = Harness(DoublesToROS, {"NumberOfDoublesInVector": 2})
    with pytest.raises(PropertyTypeError, match="NumberOfDoublesInVector cannot change while uut runs"):
        h.comp.property("NumberOfDoublesInVector").set(3)
    assert h.comp.NumberOfDoublesInVector == 2 and "out3" not in h.comp.ports
