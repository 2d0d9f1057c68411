"""SOURCES::ConstantSignal."""
import numpy as np

from deployer.testing import Harness

from blocks.sources.constant_signal import ConstantSignal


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
    assert "value" in h.comp.last_error and "vector_size" in h.comp.last_error and "3" in h.comp.last_error
