"""MATH::Gain: element-wise gain, event-driven, size checked at start."""
import logging

import numpy as np
import pytest

from deployer.testing import Harness

from blocks.math.gain import Gain
from deployer.core import State
from deployer.core.errors import PropertyTypeError


def test_output_is_gain_times_input_in_the_tick_it_arrives():
    h = Harness(Gain, {"vectorsize": 3, "gain": [2.0, -1.0, 0.5]})
    assert h.started
    h.feed("in", np.array([1.0, 2.0, 4.0]))
    h.step()
    np.testing.assert_array_equal(h.output("out"), [2.0, -2.0, 2.0])
    assert len(h.outputs("out")) == 1
    h.step(3)  # no new data: no new output
    assert len(h.outputs("out")) == 1


def test_start_fails_unless_gain_has_vectorsize_entries():
    h = Harness(Gain, {"vectorsize": 3, "gain": [1.0, 2.0]})
    assert h.configured and not h.started
    msg = h.comp.last_error
    assert "uut" in msg and "gain" in msg and "2 entries" in msg and "vectorsize" in msg and "3" in msg
    assert h.comp.state == State.Stopped


def test_configure_refuses_a_vectorsize_below_one():
    h = Harness(Gain, {"vectorsize": 0})
    assert not h.configured
    assert "vectorsize" in h.comp.last_error and "0" in h.comp.last_error


def test_sizes_are_data_and_nan_flows_through_to_the_output(caplog):
    """The library's rule (deployer/core/samples.py): a longer vector's extra elements are
    ignored, a shorter one's missing elements read as 0, each said once; NaN is carried
    to the output, so the safety downstream trips on it instead of the loop falling silent."""
    h = Harness(Gain, {"vectorsize": 2, "gain": [2.0, 3.0]})
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for _ in range(3):
            h.feed("in", np.array([1.0, 2.0, 3.0]))
            h.step()
        np.testing.assert_array_equal(h.output("out"), [2.0, 6.0])
        h.feed("in", np.array([5.0]))
        h.step()
        np.testing.assert_array_equal(h.output("out"), [10.0, 0.0])
        h.feed("in", np.array([np.nan, 1.0]))
        h.step()
    assert h.comp.state == State.Running
    out = h.output("out")
    assert np.isnan(out[0]) and out[1] == 3.0
    assert len(h.outputs("out")) == 5   # every sample gave an output
    size_logs = [r.getMessage() for r in caplog.records if "values where 2 are expected" in r.getMessage()]
    assert len(size_logs) == 1 and size_logs[0].startswith("uut: input in received 3 values")


def test_a_bad_gain_written_while_running_is_refused_and_the_old_one_kept():
    h = Harness(Gain, {"vectorsize": 2, "gain": [1.0, 1.0]})
    for bad, words in (([1.0, 2.0, 3.0], "has 3 entries ([1, 2, 3]), vectorsize is 2"),
                       ([np.nan, 1.0], "gain[0] = nan is not a finite number")):
        try:
            h.comp.property("gain").set(bad)
        except PropertyTypeError as exc:
            assert words in str(exc) and "refused while uut runs; it stays [1, 1]" in str(exc)
        else:
            raise AssertionError("accepted")
    h.feed("in", np.array([1.0, 2.0]))
    h.step()
    assert h.comp.state == State.Running
    np.testing.assert_array_equal(h.output("out"), [1.0, 2.0])
    with pytest.raises(PropertyTypeError, match="vectorsize cannot change while uut runs"):
        h.comp.property("vectorsize").set(3)
    h.comp.property("vectorsize").set(2)      # the same value: nothing changes
