"""MATH::Saturation: clamp per element."""
import logging

import numpy as np
import pytest

from deployer.testing import Harness

from blocks.math.saturation import Saturation
from deployer.core.errors import PropertyTypeError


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


def test_start_refuses_lower_above_upper_nan_and_wrong_sizes():
    h = Harness(Saturation, {"vector_size": 2, "lower": [0.0, 3.0], "upper": [1.0, 2.0]})
    assert not h.started
    assert ("uut: property lower exceeds upper at element(s) [1]: lower [0, 3], upper [1, 2]"
            in h.comp.last_error)
    h = Harness(Saturation, {"vector_size": 2, "lower": [0.0], "upper": [1.0, 2.0]})
    assert not h.started
    assert "lower has 1 entry ([0]), vector_size is 2" in h.comp.last_error
    h = Harness(Saturation, {"vector_size": 2, "lower": [0.0, np.nan], "upper": [1.0, 2.0]})
    assert not h.started and "lower holds NaN ([0, nan])" in h.comp.last_error


def test_nan_is_not_clamped_away_and_sizes_follow_the_library_rule(caplog):
    """A clamp of NaN would give a bound, a plausible value: NaN goes through instead."""
    h = Harness(Saturation, {"vector_size": 2, "lower": [0.0, 0.0], "upper": [1.0, 1.0]})
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.run({"in": np.array([np.nan, 5.0])})
        h.run({"in": np.array([0.5])})
    first, second = h.outputs("out")
    assert np.isnan(first[0]) and first[1] == 1.0
    np.testing.assert_array_equal(second, [0.5, 0.0])
    assert any("input in received 1 values where 2 are expected" in r.getMessage() for r in caplog.records)
    assert h.comp.state.name == "Running"


def test_bounds_written_while_running_are_checked_against_each_other():
    h = Harness(Saturation, {"vector_size": 1, "lower": [0.0], "upper": [1.0]})
    with pytest.raises(PropertyTypeError, match=r"lower exceeds upper .*it stays \[0\]"):
        h.comp.property("lower").set([2.0])            # above the upper bound of the moment
    with pytest.raises(PropertyTypeError, match=r"upper holds NaN"):
        h.comp.property("upper").set([np.nan])
    h.run({"in": np.array([5.0])})
    assert h.output("out").tolist() == [1.0]
    h.comp.property("upper").set([3.0])                # widening first, then the other
    h.comp.property("lower").set([2.0])
    h.run({"in": np.array([0.0])})
    assert h.output("out").tolist() == [2.0]
