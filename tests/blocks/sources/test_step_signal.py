"""SOURCES::StepSignal: per element step at step_time after start."""
import numpy as np
import pytest

from deployer.testing import Harness

from blocks.sources.step_signal import StepSignal
from deployer.core.errors import PropertyTypeError


def test_each_element_steps_at_its_own_time():
    h = Harness(StepSignal, {"vector_size": 2, "step_time": [0.003, 0.005],
                             "init_value": [0.0, 1.0], "final_value": [2.0, -1.0]}, period=0.001)
    assert h.started
    h.step(8)
    got = np.array(h.outputs("out"))
    t = np.arange(8) * 0.001
    expected = np.column_stack([np.where(t >= 0.003 - 1e-12, 2.0, 0.0), np.where(t >= 0.005 - 1e-12, -1.0, 1.0)])
    np.testing.assert_array_equal(got, expected)


def test_time_counts_from_start():
    h = Harness(StepSignal, {"vector_size": 1, "step_time": [0.002], "init_value": [0.0],
                             "final_value": [1.0]}, period=0.001, start=False)
    h.step(10)  # 10 ms pass before the start
    assert h.comp.start()
    h.step(3)
    assert [s[0] for s in h.outputs("out")] == [0.0, 0.0, 1.0]


def test_start_fails_on_wrong_sizes():
    h = Harness(StepSignal, {"vector_size": 2, "step_time": [1.0, 2.0], "init_value": [0.0],
                             "final_value": [1.0, 1.0]}, period=0.001)
    assert not h.started and "uut: property init_value has 1 entry ([0]), vector_size is 2" in h.comp.last_error


def test_a_bad_write_while_running_is_refused_and_the_old_values_kept():
    h = Harness(StepSignal, {"vector_size": 1, "step_time": [0.002], "init_value": [0.0],
                             "final_value": [1.0]}, period=0.001)
    for prop, bad in (("step_time", [np.nan]), ("final_value", [1.0, 2.0])):
        with pytest.raises(PropertyTypeError, match=f"{prop}.*refused while uut runs"):
            h.comp.property(prop).set(bad)
    h.step(3)
    assert [s[0] for s in h.outputs("out")] == [0.0, 0.0, 1.0]
