"""SOEM::AnalogOutsGeneric: routing of input vectors into the used slots of AnalogMsg outputs."""
import logging

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from budget import examples

from blocks.soem.analog_outs_generic import AnalogOutsGeneric
from deployer.core import State
from deployer.core.errors import PropertyTypeError
from deployer.core.msgs import AnalogMsg
from deployer.core.types import lookup_type
from deployer.testing import Harness

BASE = {"numberofinports": 2, "numberofoutports": 2, "input_sizes": [2, 2],
        "output_sizes": [3, 3], "output_positions": [1, 1, 0, 0, 1, 1]}


def values(h, k):
    msg = h.output(f"out{k}")
    assert isinstance(msg, AnalogMsg)
    return msg.values


def test_ports_made_at_configure():
    h = Harness(AnalogOutsGeneric, BASE)
    assert {"in1", "in2", "out1", "out2"} <= set(h.comp.ports)
    assert h.comp.port("in1").event and h.comp.port("in2").event
    assert h.comp.port("in2").size == 2 and h.comp.port("out1").type == lookup_type("AnalogMsg").name


def test_inputs_fill_the_used_slots_in_order():
    h = Harness(AnalogOutsGeneric, BASE)
    h.feed("in1", np.array([1.0, 2.0]))
    h.feed("in2", np.array([3.0, 4.0]))
    h.step()
    np.testing.assert_array_equal(values(h, 1), [1.0, 2.0, 0.0])
    np.testing.assert_array_equal(values(h, 2), [0.0, 3.0, 4.0])


def test_an_input_without_new_data_keeps_its_last_values():
    h = Harness(AnalogOutsGeneric, BASE)
    h.feed("in1", np.array([1.0, 2.0]))
    h.step()
    np.testing.assert_array_equal(values(h, 2), [0.0, 0.0, 0.0])
    h.feed("in2", np.array([3.0, 4.0]))
    h.step()
    np.testing.assert_array_equal(values(h, 1), [1.0, 2.0, 0.0])
    np.testing.assert_array_equal(values(h, 2), [0.0, 3.0, 4.0])


@settings(max_examples=examples(40), deadline=None)
@given(st.data())
def test_routing_matches_an_independent_scatter(data):
    n_in = data.draw(st.integers(1, 3))
    in_sizes = data.draw(st.lists(st.integers(1, 3), min_size=n_in, max_size=n_in))
    n_out = data.draw(st.integers(1, 3))
    total = sum(in_sizes)
    out_sizes = data.draw(st.lists(st.integers(1, 4), min_size=n_out, max_size=n_out)
                          .filter(lambda s: sum(s) >= total))
    slots = sum(out_sizes)
    used = sorted(data.draw(st.permutations(range(slots)))[:total])
    positions = [1 if j in used else 0 for j in range(slots)]
    h = Harness(AnalogOutsGeneric, {"numberofinports": n_in, "numberofoutports": n_out,
                                    "input_sizes": in_sizes, "output_sizes": out_sizes,
                                    "output_positions": positions})
    assert h.comp.state == State.Running
    xs = [np.array(data.draw(st.lists(st.floats(-2000, 2000), min_size=s, max_size=s)))
          for s in in_sizes]
    for i, x in enumerate(xs):
        h.feed(f"in{i + 1}", x)
    h.step()
    expect = np.zeros(slots)
    expect[used] = np.concatenate(xs)
    got = np.concatenate([values(h, k + 1) for k in range(n_out)])
    np.testing.assert_array_equal(got, expect)


@pytest.mark.parametrize("change, words", [
    ({"input_sizes": [2]}, ["input_sizes has 1 entry ([2]), numberofinports is 2"]),
    ({"output_sizes": [3, 3, 1]}, ["output_sizes has 3 entries ([3, 3, 1]), numberofoutports is 2"]),
    ({"output_positions": [1, 1, 0, 0, 1]}, ["output_positions has 5 entries, output_sizes [3, 3] sum to 6"]),
    ({"output_positions": [1, 1, 1, 0, 1, 1]},
     ["output_positions marks 5 slots used, the inputs (input_sizes [2, 2]) carry 4 values"]),
    ({"output_positions": [1, 2, 0, 0, 1, 1]}, ["output_positions[1] = 2 must be at most 1"]),
    ({"numberofinports": 0, "input_sizes": []}, ["numberofinports", "= 0 must be at least 1"]),
])
def test_bad_configuration_names_the_property(change, words):
    h = Harness(AnalogOutsGeneric, {**BASE, **change}, name="Motor")
    assert not h.configured
    assert h.comp.last_error.startswith("Motor:")
    for w in words:
        assert w in h.comp.last_error


def test_start_fails_when_an_input_is_not_connected():
    h = Harness(AnalogOutsGeneric, BASE, start=False)
    h.comp.port("in2").disconnect()
    assert not h.comp.start()
    assert "in2" in h.comp.last_error


def test_sizes_follow_the_library_rule_and_nan_never_reaches_the_hardware(caplog):
    h = Harness(AnalogOutsGeneric, BASE)
    h.feed("in1", np.array([1.0, 2.0]))
    h.feed("in2", np.array([3.0, 4.0]))
    h.step()
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for _ in range(2):
            h.feed("in1", np.array([1.0, 2.0, 5.0]))     # the extra value is ignored
            h.feed("in2", np.array([np.nan, 4.0]))       # NaN: 0 (no current), not garbage
            h.step()
        h.feed("in1", np.array([7.0]))                   # the missing value reads as 0
        h.feed("in2", "not numbers")                     # unreadable: NaN, so 0
        h.step()
    assert len(h.outputs("out1")) == 4                   # written every update
    np.testing.assert_array_equal(h.outputs("out2")[-2].values, [0.0, 0.0, 4.0])
    np.testing.assert_array_equal(values(h, 1), [7.0, 0.0, 0.0])
    np.testing.assert_array_equal(values(h, 2), [0.0, 0.0, 0.0])
    messages = [r.getMessage() for r in caplog.records]
    assert sum("input in1 received 3 values where 2 are expected" in m for m in messages) == 1
    assert sum("input in1 received 1 values where 2 are expected" in m for m in messages) == 0  # one per port
    assert sum("input in2 received [nan, 4.0]" in m and "not sent to the hardware" in m
               for m in messages) == 1
    assert h.comp.state == State.Running


def test_stop_writes_zeros():
    h = Harness(AnalogOutsGeneric, BASE)
    h.feed("in1", np.array([1.0, 2.0]))
    h.feed("in2", np.array([3.0, 4.0]))
    h.step()
    h.comp.stop()
    np.testing.assert_array_equal(values(h, 1), [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(values(h, 2), [0.0, 0.0, 0.0])


def test_nothing_can_change_while_running():
    h = Harness(AnalogOutsGeneric, BASE)
    for prop, value in (("input_sizes", [1, 3]), ("output_positions", [1, 0, 1, 0, 1, 1])):
        with pytest.raises(PropertyTypeError, match=f"{prop} cannot change while uut runs"):
            h.comp.property(prop).set(value)
    assert h.comp.input_sizes == [2, 2]
    h.feed("in1", np.array([1.0, 2.0]))
    h.step()
    np.testing.assert_array_equal(values(h, 1), [1.0, 2.0, 0.0])
