"""MATH::SmallerLarger: one boolean output per element."""
import numpy as np

from deployer.testing import Harness

from blocks.math.smaller_larger import SmallerLarger
from deployer.core.msgs import Bool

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
    assert not h.configured and "input_sizes" in h.comp.last_error
    h = Harness(SmallerLarger, {**PROPS, "bound_values": [1.0]})
    assert h.configured and not h.started and "bound_values" in h.comp.last_error
    h = Harness(SmallerLarger, {**PROPS, "smaller": [1, 2, 0]})
    assert not h.started and "smaller" in h.comp.last_error and "2" in h.comp.last_error


def test_reconfigure_switching_to_ros_replaces_the_outputs():
    comp = SmallerLarger("sl")
    for k, v in PROPS.items():
        comp.property(k).set(v)
    assert comp.configure()
    comp.direct_to_ROS = True
    assert comp.configure()
    assert not any(p.startswith("out") and not p.startswith("outmsg") for p in comp.ports)
    assert {"outmsg1", "outmsg2", "outmsg3"} <= set(comp.ports)
