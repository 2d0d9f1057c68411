"""MATH::Mux: concatenation, triggered by in1."""
import numpy as np

from deployer.testing import Harness

from blocks.math.mux import Mux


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
    assert not h.configured and "input_sizes" in h.comp.last_error and "number_of_inputs" in h.comp.last_error
    h = Harness(Mux, {"number_of_inputs": 2, "input_sizes": [2, 0]})
    assert not h.configured and "[2, 0]" in h.comp.last_error


def test_wrong_size_on_in1_is_skipped():
    h = Harness(Mux, {"number_of_inputs": 2, "input_sizes": [1, 1]})
    h.run({"in1": np.array([1.0, 2.0])})
    assert h.output("out") is None and h.comp.state.name == "Running"
