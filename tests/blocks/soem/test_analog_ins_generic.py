"""SOEM::AnalogInsGeneric: picking 1-based entries of AnalogMsg inputs into output vectors."""
import logging

import numpy as np
import pytest

from blocks.soem.analog_ins_generic import AnalogInsGeneric
from deployer.core import State
from deployer.core.errors import PropertyTypeError
from deployer.core.msgs import AnalogMsg, Float32MultiArray
from deployer.testing import Harness

# SERGIO-like: forceSensors of two boards (battery, thermistor, emergency / three emergency lines)
BASE = {"inport_dimensions": [3, 3], "outport_dimensions": [1, 1, 4],
        "from_which_inport": [1, 1, 1, 2, 2, 2], "from_which_entry": [1, 2, 3, 1, 2, 3]}


def test_ports_are_made_at_configure_numbered_from_one():
    h = Harness(AnalogInsGeneric, BASE)
    names = set(h.comp.ports)
    assert {"beckhoffmsg_in_1", "beckhoffmsg_in_2", "stdvect_out_1", "stdvect_out_3",
            "rosmsg_out_1", "rosmsg_out_3"} <= names
    assert "beckhoffmsg_in_0" not in names
    assert h.comp.port("beckhoffmsg_in_1").event
    assert h.comp.port("stdvect_out_3").size == 4
    assert h.comp.port("rosmsg_out_2").type == "std_msgs/Float32MultiArray"


def test_entries_are_picked_one_based():
    h = Harness(AnalogInsGeneric, BASE)
    h.feed("beckhoffmsg_in_1", AnalogMsg(values=np.array([24.5, 3.3, 2.9])))
    h.feed("beckhoffmsg_in_2", AnalogMsg(values=np.array([2.8, 0.1, 2.7])))
    h.step()
    np.testing.assert_array_equal(h.output("stdvect_out_1"), [24.5])
    np.testing.assert_array_equal(h.output("stdvect_out_2"), [3.3])
    np.testing.assert_array_equal(h.output("stdvect_out_3"), [2.9, 2.8, 0.1, 2.7])
    ros = h.output("rosmsg_out_3")
    assert isinstance(ros, Float32MultiArray)
    np.testing.assert_allclose(ros.data, [2.9, 2.8, 0.1, 2.7], rtol=1e-6)


def test_entries_can_be_reordered_and_repeated():
    props = {"inport_dimensions": [2], "outport_dimensions": [3],
             "from_which_inport": [1, 1, 1], "from_which_entry": [2, 1, 2]}
    h = Harness(AnalogInsGeneric, props)
    h.feed("beckhoffmsg_in_1", AnalogMsg(values=np.array([5.0, 6.0])))
    h.step()
    np.testing.assert_array_equal(h.output("stdvect_out_1"), [6.0, 5.0, 6.0])


@pytest.mark.parametrize("change, words", [
    ({"from_which_inport": [1, 1, 1, 2, 2]}, ["from_which_inport", "5 entries", "sum to 6"]),
    ({"from_which_entry": [1, 2, 3, 1, 2, 4]}, ["from_which_entry[5]", "is 4", "1..3"]),
    ({"from_which_inport": [1, 1, 1, 2, 2, 3]}, ["from_which_inport[5]", "is 3", "1..2"]),
    ({"from_which_entry": [0, 2, 3, 1, 2, 3]}, ["from_which_entry[0]", "is 0"]),
    ({"inport_dimensions": []}, ["inport_dimensions is empty"]),
    ({"outport_dimensions": [1, 0, 5]}, ["outport_dimensions[1] = 0 must be at least 1"]),
])
def test_bad_configuration_names_the_property(change, words):
    h = Harness(AnalogInsGeneric, {**BASE, **change}, name="Ains")
    assert not h.configured
    assert h.comp.last_error.startswith("Ains:")
    for w in words:
        assert w in h.comp.last_error


def test_start_fails_when_an_input_is_not_connected():
    h = Harness(AnalogInsGeneric, BASE, start=False)
    h.comp.port("beckhoffmsg_in_2").disconnect()
    assert not h.comp.start()
    assert "beckhoffmsg_in_2" in h.comp.last_error


def test_short_messages_read_zeros_and_nan_is_picked_as_it_is(caplog):
    """They used to hold the last good value: a measurement that stood still in silence.
    Now the library's size rule applies, and NaN reaches the safeties behind the picks."""
    h = Harness(AnalogInsGeneric, BASE)
    h.feed("beckhoffmsg_in_1", AnalogMsg(values=np.array([24.0, 3.0, 2.5])))
    h.feed("beckhoffmsg_in_2", AnalogMsg(values=np.array([2.1, 2.2, 2.3])))
    h.step()
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for _ in range(2):
            h.feed("beckhoffmsg_in_1", AnalogMsg(values=np.array([1.0])))
            h.feed("beckhoffmsg_in_2", AnalogMsg(values=np.array([2.0, np.nan, 2.4])))
            h.step()
    np.testing.assert_array_equal(h.output("stdvect_out_1"), [1.0])
    np.testing.assert_array_equal(h.output("stdvect_out_2"), [0.0])
    out = h.output("stdvect_out_3")
    assert out[:2].tolist() == [0.0, 2.0] and np.isnan(out[2]) and out[3] == 2.4
    assert np.isnan(h.output("rosmsg_out_3").data[2])
    messages = [r.getMessage() for r in caplog.records]
    assert len(messages) == 1   # NaN is a value: only the size is reported, once
    assert messages[0].startswith("uut: input beckhoffmsg_in_1 received 1 values where 3 are "
                                  "expected: the missing elements read as 0")
    h.feed("beckhoffmsg_in_1", AnalogMsg(values=["a", "b", "c"]))  # not numbers: NaN
    h.step()
    assert np.isnan(h.output("stdvect_out_1")).all()
    assert h.comp.state == State.Running


def test_nothing_can_change_while_running():
    h = Harness(AnalogInsGeneric, BASE)
    for prop, value in (("from_which_entry", [1, 1, 1, 1, 1, 1]), ("inport_dimensions", [3])):
        with pytest.raises(PropertyTypeError, match=f"{prop} cannot change while uut runs"):
            h.comp.property(prop).set(value)
    assert h.comp.from_which_entry == BASE["from_which_entry"]
    h.feed("beckhoffmsg_in_1", AnalogMsg(values=np.array([24.5, 3.3, 2.9])))
    h.step()
    np.testing.assert_array_equal(h.output("stdvect_out_2"), [3.3])


def test_a_longer_message_is_accepted():
    h = Harness(AnalogInsGeneric, {"inport_dimensions": [2], "outport_dimensions": [2],
                                   "from_which_inport": [1, 1], "from_which_entry": [1, 2]})
    h.feed("beckhoffmsg_in_1", AnalogMsg(values=np.array([1.0, 2.0, 3.0])))
    h.step()
    np.testing.assert_array_equal(h.output("stdvect_out_1"), [1.0, 2.0])
