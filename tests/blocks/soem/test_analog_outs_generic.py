"""SOEM::AnalogOutsGeneric: routing of input vectors into the used slots of AnalogMsg outputs."""
import logging

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from blocks.soem.analog_outs_generic import AnalogOutsGeneric
from deployer.core import State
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


@settings(max_examples=40, deadline=None)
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
    ({"input_sizes": [2]}, ["input_sizes", "numberofinports is 2"]),
    ({"output_sizes": [3, 3, 1]}, ["output_sizes", "numberofoutports is 2"]),
    ({"output_positions": [1, 1, 0, 0, 1]}, ["output_positions", "5 entries"]),
    ({"output_positions": [1, 1, 1, 0, 1, 1]}, ["output_positions", "5 slots used", "4 values"]),
    ({"output_positions": [1, 2, 0, 0, 1, 1]}, ["output_positions", "0 and 1"]),
    ({"numberofinports": 0, "input_sizes": []}, ["numberofinports", "0"]),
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


def test_bad_samples_send_zeros_not_garbage_and_log_once(caplog):
    h = Harness(AnalogOutsGeneric, BASE)
    h.feed("in1", np.array([1.0, 2.0]))
    h.feed("in2", np.array([3.0, 4.0]))
    h.step()
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for _ in range(2):
            h.feed("in1", np.array([1.0, 2.0, 5.0]))
            h.feed("in2", np.array([np.nan, 4.0]))
            h.step()
    np.testing.assert_array_equal(values(h, 1), [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(values(h, 2), [0.0, 0.0, 4.0])
    assert len([r for r in caplog.records if "in1" in r.message]) == 1
    assert len([r for r in caplog.records if "in2" in r.message]) == 1
    assert h.comp.state == State.Running


def test_stop_writes_zeros():
    h = Harness(AnalogOutsGeneric, BASE)
    h.feed("in1", np.array([1.0, 2.0]))
    h.feed("in2", np.array([3.0, 4.0]))
    h.step()
    h.comp.stop()
    np.testing.assert_array_equal(values(h, 1), [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(values(h, 2), [0.0, 0.0, 0.0])


def test_sizes_changed_while_running_route_as_numpy_does():
    """The routing runs on floats while the sizes are the configured ones; after a script
    changes them while running it is numpy's scatter as before (here: one value
    broadcast into every used slot; too few values: an error)."""
    h = Harness(AnalogOutsGeneric, {**BASE, "numberofinports": 1, "input_sizes": [4]})
    h.feed("in1", np.array([1.0, 2.0, 3.0, 4.0]))
    h.step()
    np.testing.assert_array_equal(values(h, 1), [1.0, 2.0, 0.0])
    np.testing.assert_array_equal(values(h, 2), [0.0, 3.0, 4.0])
    h.comp.input_sizes = [1]
    h.feed("in1", np.array([7.0]))
    h.step()
    np.testing.assert_array_equal(values(h, 1), [7.0, 7.0, 0.0])
    np.testing.assert_array_equal(values(h, 2), [0.0, 7.0, 7.0])
    h.comp.input_sizes = [3]
    h.feed("in1", np.array([1.0, 2.0, 3.0]))
    h.step()
    assert h.comp.state == State.Exception
