"""MATH::Mux: concatenation, triggered by in1."""
import logging

import numpy as np
import pytest

from deployer.testing import Harness

from blocks.math.mux import Mux
from deployer.core.errors import PropertyTypeError


def test_concatenates_in_order_with_unwritten_inputs_as_zeros():
    h = Harness(Mux, {"number_of_inputs": 3, "input_sizes": [2, 1, 3]})
    assert h.started
    assert h.comp.ports["out"].size == 6 and h.comp.ports["in1"].event and not h.comp.ports["in3"].event
    h.feed("in3", np.array([7.0, 8.0, 9.0]))
    h.step()
    assert h.output("out") is None
    h.feed("in1", np.array([1.0, 2.0]))
    h.step()
    np.testing.assert_array_equal(h.output("out"), [1, 2, 0, 7, 8, 9])
    h.feed("in2", np.array([3.0]))
    h.feed("in1", np.array([4.0, 5.0]))
    h.step()
    np.testing.assert_array_equal(h.output("out"), [4, 5, 3, 7, 8, 9])


def test_configuration_errors():
    h = Harness(Mux, {"number_of_inputs": 2, "input_sizes": [2]})
    assert not h.configured
    assert "input_sizes has 1 entry ([2]), number_of_inputs is 2" in h.comp.last_error
    h = Harness(Mux, {"number_of_inputs": 2, "input_sizes": [2, 0]})
    assert not h.configured and "input_sizes[1] = 0 must be at least 1" in h.comp.last_error


def test_input_sizes_given_as_an_array_of_doubles_is_taken_as_ints():
    """The real scripts write ``input_sizes = array(1.0)``: integral doubles coerce."""
    h = Harness(Mux, {"number_of_inputs": 1, "input_sizes": np.array([2.0])})
    assert h.started and h.comp.input_sizes == [2]


def test_bad_samples_are_written_not_skipped(caplog):
    h = Harness(Mux, {"number_of_inputs": 2, "input_sizes": [1, 2]})
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.run({"in2": np.array([5.0]), "in1": np.array([1.0, 2.0])})
        np.testing.assert_array_equal(h.output("out"), [1.0, 5.0, 0.0])  # extra ignored, missing 0
        h.run({"in2": np.array([np.nan, 3.0]), "in1": np.array([4.0])})
    out = h.output("out")
    assert out[0] == 4.0 and np.isnan(out[1]) and out[2] == 3.0
    h.run({"in1": object()})                                # unreadable: NaN
    assert np.isnan(h.output("out")[0]) and h.output("out")[2] == 3.0
    assert len(h.outputs("out")) == 3 and h.comp.state.name == "Running"
    messages = [r.getMessage() for r in caplog.records]
    assert any("input in1 received 2 values where 1 are expected" in m for m in messages)
    assert any("input in2 received 1 values where 2 are expected" in m for m in messages)


def test_input_sizes_cannot_change_while_running():
    h = Harness(Mux, {"number_of_inputs": 2, "input_sizes": [1, 1]})
    with pytest.raises(PropertyTypeError, match="input_sizes cannot change while uut runs"):
        h.comp.property("input_sizes").set([2, 1])
    assert h.comp.input_sizes == [1, 1]
    h.run({"in1": np.array([1.0])})
    np.testing.assert_array_equal(h.output("out"), [1.0, 0.0])
