"""SOURCES::ConstantSignal."""
import numpy as np
import pytest

from deployer.testing import Harness

from blocks.sources.constant_signal import ConstantSignal
from deployer.core.errors import PropertyTypeError


def test_writes_value_every_period():
    h = Harness(ConstantSignal, {"vector_size": 2, "value": [1.5, -2.0]}, period=0.002)
    assert h.started
    h.step(10)
    samples = h.outputs("out")
    assert len(samples) == 5
    for s in samples:
        np.testing.assert_array_equal(s, [1.5, -2.0])
    assert samples[0] is not samples[1]  # a fresh object per write


def test_start_fails_on_wrong_value_size():
    h = Harness(ConstantSignal, {"vector_size": 3, "value": [1.0]}, period=0.001)
    assert h.configured and not h.started
    assert "uut: property value has 1 entry ([1]), vector_size is 3" in h.comp.last_error


def test_configure_refuses_a_vector_size_below_one():
    h = Harness(ConstantSignal, {"vector_size": 0}, period=0.001)
    assert not h.configured and "vector_size" in h.comp.last_error and "at least 1" in h.comp.last_error


def test_a_bad_value_written_while_running_is_refused_and_the_old_one_written_on():
    """It used to be accepted and the output held (silence); now the write fails."""
    h = Harness(ConstantSignal, {"vector_size": 2, "value": [1.0, 2.0]}, period=0.001)
    h.step()
    for bad, words in (([1.0], "value has 1 entry ([1]), vector_size is 2"),
                       ([1.0, np.inf], "value[1] = inf is not a finite number")):
        with pytest.raises(PropertyTypeError) as err:
            h.comp.property("value").set(bad)
        assert words in str(err.value) and "it stays [1, 2]" in str(err.value)
    h.step()
    assert len(h.outputs("out")) == 2
    np.testing.assert_array_equal(h.output("out"), [1.0, 2.0])
    h.comp.property("value").set([3.0, 4.0])
    h.step()
    np.testing.assert_array_equal(h.output("out"), [3.0, 4.0])
