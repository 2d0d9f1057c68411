"""MATH::Saturation: clamp per element."""
import numpy as np

from deployer.testing import Harness

from blocks.math.saturation import Saturation


def test_clamps_each_element_to_its_bounds():
    h = Harness(Saturation, {"vector_size": 3, "lower": [-1.0, 0.0, -np.inf], "upper": [1.0, 2.0, 0.5]})
    assert h.started
    x = np.array([-3.0, 1.5, 7.0])
    h.feed("in", x)
    h.step()
    np.testing.assert_array_equal(h.output("out"), np.clip(x, [-1.0, 0.0, -np.inf], [1.0, 2.0, 0.5]))
    h.feed("in", np.array([0.2, -5.0, -1e9]))
    h.step()
    np.testing.assert_array_equal(h.output("out"), [0.2, 0.0, -1e9])


def test_start_refuses_lower_above_upper_and_wrong_sizes():
    h = Harness(Saturation, {"vector_size": 2, "lower": [0.0, 3.0], "upper": [1.0, 2.0]})
    assert not h.started
    assert "lower exceeds upper" in h.comp.last_error and "[1]" in h.comp.last_error
    h = Harness(Saturation, {"vector_size": 2, "lower": [0.0], "upper": [1.0, 2.0]})
    assert not h.started
    assert "lower" in h.comp.last_error and "1 entries" in h.comp.last_error


def test_wrong_size_sample_is_skipped():
    h = Harness(Saturation, {"vector_size": 2, "lower": [0.0, 0.0], "upper": [1.0, 1.0]})
    h.feed("in", np.array([0.5]))
    h.step()
    assert h.output("out") is None and h.comp.state.name == "Running"
