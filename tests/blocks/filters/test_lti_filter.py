"""Behaviour every linear filter bank shares: zero state at start, bad samples."""
import numpy as np
import pytest
from scipy import signal

from deployer.testing import Harness
from blocks.filters.first_order_low_pass import FirstOrderLowPass
from blocks.filters.lead_lag import LeadLag
from blocks.filters.pid import PID
from blocks.filters.second_order_low_passes import SecondOrderLowPasses
from blocks.filters.skewed_notch import SkewedNotch
from blocks.filters.weak_integrators import WeakIntegrators
from filters_support import drive, warnings_of

CASES = {
    "low-pass 2": (SecondOrderLowPasses, {"pole_frequency": [100.0, 40.0], "pole_damping": [0.7, 0.4]}),
    "low-pass 1": (FirstOrderLowPass, {"pole_frequency": [100.0, 40.0]}),
    "lead-lag": (LeadLag, {"zero_frequency": [15.0, 3.3], "pole_frequency": [50.0, 30.0]}),
    "weak integrator": (WeakIntegrators, {"zero_frequency": [20.0, 2.0]}),
    "notch": (SkewedNotch, {"zero_frequency": [35.0, 35.0], "zero_damping": [0.05, 0.0],
                            "pole_frequency": [35.0, 50.0], "pole_damping": [0.5, 0.5]}),
    "pid": (PID, {"kp": [2.0, 1.0], "ki": [10.0, 0.0], "kd": [0.01, 0.0],
                  "derivative_pole_frequency": [100.0, 100.0]}),
}


def make(case):
    cls, props = CASES[case]
    return Harness(cls, {"vector_size": 2, "sampling_time": 0.001, **props})


def reference(h, x):
    return np.stack([signal.lfilter(h.comp.b[i], h.comp.a[i], x[:, i]) for i in range(2)], 1)


@pytest.mark.parametrize("case", CASES)
def test_restart_begins_from_zero_state(case):
    h = make(case)
    x = np.random.default_rng(8).normal(size=(60, 2))
    first = drive(h, x)
    assert h.comp.stop() and h.comp.start()
    np.testing.assert_array_equal(drive(h, x), first)


@pytest.mark.parametrize("case", CASES)
def test_nan_element_is_reported_once_and_skipped(case, caplog):
    h = make(case)
    bad = CASES[case][0].bad_output
    x = np.random.default_rng(9).normal(size=(80, 2))
    xb = x.copy()
    xb[[10, 11, 40], 1] = np.nan
    y = drive(h, xb)
    # the other element is untouched, the bad one outputs bad_output and holds its state
    np.testing.assert_allclose(y[:, 0], reference(h, x)[:, 0], rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(y[[10, 11, 40], 1], bad)
    keep = [k for k in range(80) if k not in (10, 11, 40)]
    np.testing.assert_allclose(y[keep, 1], reference(h, x[keep])[:, 1], rtol=1e-12, atol=1e-12)
    msgs = [m for m in warnings_of(caplog) if "in[1] = nan" in m]
    assert len(msgs) == 1 and msgs[0].startswith("uut: ")


@pytest.mark.parametrize("case", CASES)
def test_wrong_size_sample_does_not_touch_the_state(case, caplog):
    h = make(case)
    bad = CASES[case][0].bad_output
    x = np.random.default_rng(10).normal(size=(30, 2))
    y1 = drive(h, x[:15])
    h.feed("in", np.ones(3))
    h.step()
    np.testing.assert_array_equal(h.output("out"), [bad, bad])
    y2 = drive(h, x[15:])
    np.testing.assert_allclose(np.vstack([y1, y2]), reference(h, x), rtol=1e-12, atol=1e-12)
    assert any("input in received 3 values, expected 2" in m for m in warnings_of(caplog))


def test_signal_filters_pass_nan_on_so_a_safety_sees_it():
    assert np.isnan(SecondOrderLowPasses.bad_output)
    assert PID.bad_output == 0.0  # an effort: zero is the safe value


def test_writes_only_on_new_data():
    h = make("low-pass 1")
    h.step(5)
    assert h.output("out") is None
    drive(h, [[1.0, 1.0]])
    h.step(3)
    assert len(h.outputs("out")) == 1
