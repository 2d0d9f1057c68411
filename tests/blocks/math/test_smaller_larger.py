"""MATH::SmallerLarger: one boolean output per element."""
import logging

import numpy as np
import pytest

from deployer.testing import Harness

from blocks.math.smaller_larger import SmallerLarger
from deployer.core.errors import PropertyTypeError
from deployer.core.msgs import Bool
from deployer.script import values

PROPS = {"numberofinports": 2, "input_sizes": [2, 1], "bound_values": [1.0, 2.0, 3.0],
         "smaller": [1, 0, 1]}


def test_bool_outputs_per_element_over_all_inputs():
    h = Harness(SmallerLarger, PROPS)
    assert h.started
    assert {"in1", "in2", "out1", "out2", "out3"} <= set(h.comp.ports)
    assert "outmsg1" not in h.comp.ports
    h.feed("in1", np.array([0.5, 2.5]))
    h.step()
    assert h.output("out1") is True and h.output("out2") is True and h.output("out3") is None
    h.feed("in2", np.array([3.0]))  # strict: 3 < 3 is false
    h.step()
    assert h.output("out3") is False
    h.feed("in1", np.array([1.0, 2.0]))  # strict both ways
    h.step()
    assert h.output("out1") is False and h.output("out2") is False


def test_direct_to_ros_gives_std_msgs_bool_outmsg_ports():
    h = Harness(SmallerLarger, {**PROPS, "direct_to_ROS": True})
    assert h.started
    assert "out1" not in h.comp.ports
    assert h.comp.ports["outmsg2"].type == "std_msgs/Bool"
    h.feed("in1", np.array([0.0, 5.0]))
    h.step()
    assert h.output("outmsg1") == Bool(True) and h.output("outmsg2") == Bool(True)


def test_configuration_errors_name_the_property():
    h = Harness(SmallerLarger, {**PROPS, "input_sizes": [2]})
    assert not h.configured and "input_sizes has 1 entry ([2]), numberofinports is 2" in h.comp.last_error
    h = Harness(SmallerLarger, {**PROPS, "bound_values": [1.0]})
    assert h.configured and not h.started
    assert ("uut: property bound_values has 1 entry ([1]), one per element of the inputs: "
            "input_sizes [2, 1] sum to 3") in h.comp.last_error
    h = Harness(SmallerLarger, {**PROPS, "smaller": [1, 2, 0]})
    assert not h.started and "smaller[1] = 2 must be at most 1" in h.comp.last_error


def test_the_real_scripts_constructors_give_one_input_of_one_element_compared_smaller():
    """SERGIO's base script: ``input_sizes = array(1.0)`` (integral doubles coerce to
    ints) and ``smaller = ints(1)``, which RTT reads as ``[1]``: the motor temperature is
    fine while below its bound. Read the other way round the safety would be inverted."""
    h = Harness(SmallerLarger, {"numberofinports": 1, "input_sizes": values.make_array(1.0),
                                "bound_values": values.make_array(30.0), "smaller": values.make_ints(1)})
    assert h.started and h.comp.input_sizes == [1] and h.comp.smaller == [1]
    h.run({"in1": np.array([23.0])})
    assert h.output("out1") is True
    h.run({"in1": np.array([31.0])})
    assert h.output("out1") is False


def test_nan_reads_false_either_way_and_is_reported_once(caplog):
    h = Harness(SmallerLarger, PROPS)
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for _ in range(2):
            h.run({"in1": np.array([np.nan, np.nan])})
        h.run({"in2": np.array([])})                 # the missing element reads as 0
    assert h.output("out1") is False and h.output("out2") is False
    assert len(h.outputs("out1")) == 2               # written, not skipped
    assert h.output("out3") is True                  # 0 < 3
    messages = [r.getMessage() for r in caplog.records]
    assert sum("input in1 received NaN" in m for m in messages) == 1
    assert sum("input in2 received 0 values where 1 are expected" in m for m in messages) == 1


def test_bad_writes_while_running_are_refused_and_the_old_values_kept():
    h = Harness(SmallerLarger, PROPS)
    for prop, bad, words in (("bound_values", [1.0, 2.0], "has 2 entries ([1, 2]), one per element"),
                             ("bound_values", [1.0, np.nan, 3.0], "bound_values[1] = nan is not a finite"),
                             ("smaller", [1, 1, 5], "smaller[2] = 5 must be at most 1")):
        with pytest.raises(PropertyTypeError, match="refused while uut runs") as err:
            h.comp.property(prop).set(bad)
        assert words in str(err.value)
    with pytest.raises(PropertyTypeError, match="direct_to_ROS cannot change while uut runs"):
        h.comp.property("direct_to_ROS").set(True)
    h.run({"in1": np.array([0.5, 2.5])})
    assert h.output("out1") is True and h.output("out2") is True
    h.comp.property("bound_values").set([0.0, 2.0, 3.0])  # a good write takes effect
    h.run({"in1": np.array([0.5, 2.5])})
    assert h.output("out1") is False


def test_reconfigure_switching_to_ros_replaces_the_outputs():
    comp = SmallerLarger("sl")
    for k, v in PROPS.items():
        comp.property(k).set(v)
    assert comp.configure()
    comp.direct_to_ROS = True
    assert comp.configure()
    assert not any(p.startswith("out") and not p.startswith("outmsg") for p in comp.ports)
    assert {"outmsg1", "outmsg2", "outmsg3"} <= set(comp.ports)
