"""MATH::Gain: element-wise gain, event-driven, size checked at start."""
import logging

import numpy as np

from harness import Harness

from blocks.math.gain import Gain
from deployer.core import State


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


def test_wrong_size_or_nan_at_run_time_is_skipped_and_logged_once(caplog):
    h = Harness(Gain, {"vectorsize": 2, "gain": [1.0, 1.0]})
    h.feed("in", np.array([1.0, 1.0]))
    h.step()
    with caplog.at_level(logging.ERROR, logger="deployer"):
        for _ in range(3):
            h.feed("in", np.array([1.0, 2.0, 3.0]))
            h.step()
        h.feed("in", np.array([np.nan, 1.0]))
        h.step()
    assert h.comp.state == State.Running
    assert len(h.outputs("out")) == 1  # bad samples produced nothing
    size_logs = [r for r in caplog.records if "3 values" in r.getMessage()]
    assert len(size_logs) == 1 and "uut" in size_logs[0].getMessage()
    assert any("non-finite" in r.getMessage() for r in caplog.records)
    h.feed("in", np.array([3.0, 4.0]))
    h.step()
    np.testing.assert_array_equal(h.output("out"), [3.0, 4.0])


def test_gain_resized_while_running_skips_instead_of_crashing():
    h = Harness(Gain, {"vectorsize": 2, "gain": [1.0, 1.0]})
    h.comp.property("gain").set([1.0, 2.0, 3.0])
    h.feed("in", np.array([1.0, 1.0]))
    h.step()
    assert h.comp.state == State.Running and h.output("out") is None
