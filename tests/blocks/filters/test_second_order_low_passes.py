"""FILTERS::SecondOrderLowPasses."""
import numpy as np
import pytest
from scipy import signal

from deployer.testing import Harness
from blocks.filters.second_order_low_passes import SecondOrderLowPasses
from filters_support import TS, continuous_at, discrete_at, drive, prewarped, warnings_of


def proto(f, d):
    w = 2 * np.pi * f
    return [1.0], [1 / w**2, 2 * d / w, 1.0]


def make(f, d, **kw):
    props = {"vector_size": len(f), "sampling_time": TS, "pole_frequency": f, "pole_damping": d}
    props.update(kw)
    return Harness(SecondOrderLowPasses, props)


def test_golden_coefficients():
    h = make([100.0], [0.7])
    assert h.configured and h.started
    np.testing.assert_allclose(h.comp.b[0], [0.067655, 0.135310, 0.067655], atol=1e-6, rtol=0)
    np.testing.assert_allclose(h.comp.a[0], [1, -1.146363, 0.416983], atol=1e-6, rtol=0)


def test_response_at_the_pole_equals_the_continuous_filter():
    f, d = [100.0, 20.0, 333.0], [0.7, 0.2, 1.5]
    h = make(f, d)
    for i in range(3):
        hd = discrete_at(h.comp.b[i], h.comp.a[i], f[i])
        assert abs(hd - continuous_at(*proto(f[i], d[i]), f[i])) < 1e-12
        assert abs(abs(hd) - 1 / (2 * d[i])) < 1e-9  # |H(jw)| = 1/(2d) at the pole


def test_time_response_equals_lfilter():
    f, d = [100.0, 45.0], [0.7, 0.5]
    h = make(f, d)
    x = np.random.default_rng(0).normal(size=(500, 2))
    y = drive(h, x)
    for i in range(2):
        np.testing.assert_allclose(y[:, i], signal.lfilter(*prewarped(*proto(f[i], d[i]), f[i]), x[:, i]),
                                   rtol=1e-12, atol=1e-12)


def test_unit_dc_gain():
    h = make([50.0], [0.7])
    y = drive(h, np.ones((300, 1)))
    assert abs(y[-1, 0] - 1.0) < 1e-9


def test_pole_at_nyquist_is_a_pass_through_with_a_warning(caplog):
    h = make([500.0, 100.0], [0.7, 0.7])
    assert h.configured
    msgs = warnings_of(caplog)
    assert any("uut" in m and "pole_frequency[0] = 500 Hz" in m and "pass-through" in m for m in msgs)
    x = np.random.default_rng(3).normal(size=(20, 2))
    y = drive(h, x)
    np.testing.assert_array_equal(y[:, 0], x[:, 0])


@pytest.mark.parametrize("f, d, text", [
    ([100.0, 50.0], [0.7], "uut: property pole_frequency has 2 entries ([100, 50]), vector_size is 1"),
    ([100.0], [0.7, 0.7], "uut: property pole_damping has 2 entries ([0.7, 0.7]), vector_size is 1"),
    ([600.0], [0.7], "uut: property pole_frequency[0] = 600 Hz is above Nyquist (500 Hz at sampling_time 0.001 s)"),
    ([-5.0], [0.7], "uut: property pole_frequency[0] = -5 Hz must be positive"),
    ([0.0], [0.7], "uut: property pole_frequency[0] = 0 Hz must be positive"),
    ([100.0], [-0.1], "uut: property pole_damping[0] = -0.1 must not be negative"),
])
def test_bad_properties_fail_configure(f, d, text):
    h = Harness(SecondOrderLowPasses, {"vector_size": 1, "pole_frequency": f, "pole_damping": d})
    assert not h.configured
    assert h.comp.last_error == text


def test_declared_interface():
    h = make([100.0], [0.7])
    assert set(h.comp.ports) == {"in", "out"} and h.comp.port("in").event
    assert {"vector_size", "sampling_time", "pole_frequency", "pole_damping"} <= set(h.comp.properties)


def test_zero_damping_is_accepted_with_a_warning(caplog):
    h = make([50.0], [0.0])
    assert h.configured
    assert any("pole_damping[0] = 0" in m and "undamped" in m for m in warnings_of(caplog))
    p = np.roots(h.comp.a[0])
    np.testing.assert_allclose(np.abs(p), 1.0, rtol=1e-12)  # poles on the unit circle
