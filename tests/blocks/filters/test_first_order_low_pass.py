"""FILTERS::FirstOrderLowPass (ours)."""
import numpy as np
import pytest
from scipy import signal

from deployer.testing import Harness
from blocks.filters.first_order_low_pass import FirstOrderLowPass
from filters_support import TS, continuous_at, discrete_at, drive, prewarped, warnings_of


def proto(f):
    return [1.0], [1 / (2 * np.pi * f), 1.0]


def make(f, ts=TS):
    return Harness(FirstOrderLowPass, {"vector_size": len(f), "sampling_time": ts, "pole_frequency": f})


def test_response_at_the_pole_is_minus_3_db_and_minus_45_degrees():
    f = [10.0, 120.0, 400.0]
    h = make(f)
    for i in range(3):
        hd = discrete_at(h.comp.b[i], h.comp.a[i], f[i])
        assert abs(hd - continuous_at(*proto(f[i]), f[i])) < 1e-12
        assert abs(hd - (0.5 - 0.5j)) < 1e-12


def test_time_response_equals_lfilter():
    f = [10.0, 120.0]
    h = make(f)
    x = np.random.default_rng(4).normal(size=(400, 2))
    y = drive(h, x)
    for i in range(2):
        np.testing.assert_allclose(y[:, i], signal.lfilter(*prewarped(*proto(f[i]), f[i]), x[:, i]),
                                   rtol=1e-12, atol=1e-12)


def test_sampling_time_sets_the_design():
    h = make([100.0], ts=0.0005)
    b, a = prewarped(*proto(100.0), 100.0, ts=0.0005)
    np.testing.assert_allclose(h.comp.b[0], b, rtol=1e-12)
    np.testing.assert_allclose(h.comp.a[0], a, rtol=1e-12)


def test_nyquist_pass_through(caplog):
    h = make([500.0])
    assert h.configured
    assert any("pole_frequency[0] = 500 Hz" in m for m in warnings_of(caplog))
    assert drive(h, [[0.3], [-2.0]]).ravel().tolist() == [0.3, -2.0]


@pytest.mark.parametrize("props, text", [
    ({"pole_frequency": [1.0, 2.0]}, "uut: property pole_frequency has 2 entries ([1, 2]), vector_size is 1"),
    ({"pole_frequency": [501.0]}, "uut: property pole_frequency[0] = 501 Hz is above Nyquist"),
    ({"pole_frequency": [10.0], "sampling_time": 0.0}, "uut: property sampling_time = 0 must be positive"),
    ({"pole_frequency": [10.0], "sampling_time": float("nan")},
     "uut: property sampling_time = nan is not a finite number"),
    ({"pole_frequency": [], "vector_size": 0}, "uut: property vector_size = 0 must be at least 1"),
])
def test_bad_properties_fail_configure(props, text):
    h = Harness(FirstOrderLowPass, props)
    assert not h.configured
    assert h.comp.last_error.startswith(text)


def test_nyquist_is_that_of_the_sampling_time():
    assert make([600.0], ts=0.0005).configured
    h = make([600.0], ts=0.001)
    assert not h.configured
    assert h.comp.last_error == ("uut: property pole_frequency[0] = 600 Hz is above Nyquist "
                                 "(500 Hz at sampling_time 0.001 s)")
