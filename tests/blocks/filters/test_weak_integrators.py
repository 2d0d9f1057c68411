"""FILTERS::WeakIntegrators."""
import numpy as np
import pytest
from scipy import signal

from deployer.testing import Harness
from blocks.filters.weak_integrators import WeakIntegrators
from filters_support import TS, continuous_at, discrete_at, drive, prewarped, warnings_of


def proto(fz):
    return [1.0, 2 * np.pi * fz], [1.0, 0.0]


def make(fz):
    return Harness(WeakIntegrators, {"vector_size": len(fz), "sampling_time": TS, "zero_frequency": fz})


def test_golden_coefficients():
    h = make([20.0])
    np.testing.assert_allclose(h.comp.b[0], [1.062915, -0.937085], atol=1e-6, rtol=0)
    np.testing.assert_allclose(h.comp.a[0], [1, -1], atol=1e-6, rtol=0)


def test_response_at_the_zero_equals_the_continuous_filter():
    fz = [20.0, 2.0, 7.0]
    h = make(fz)
    for i in range(3):
        hd = discrete_at(h.comp.b[i], h.comp.a[i], fz[i])
        assert abs(hd - continuous_at(*proto(fz[i]), fz[i])) < 1e-9
        assert abs(hd - (1 - 1j)) < 1e-9


def test_time_response_equals_lfilter():
    fz = [20.0, 2.0]
    h = make(fz)
    x = np.random.default_rng(6).normal(size=(500, 2))
    y = drive(h, x)
    for i in range(2):
        np.testing.assert_allclose(y[:, i], signal.lfilter(*prewarped(*proto(fz[i]), fz[i]), x[:, i]),
                                   rtol=1e-12, atol=1e-12)


def test_a_constant_input_ramps():
    h = make([20.0])
    y = drive(h, np.ones((101, 1)))[:, 0]
    slope = np.diff(y)
    np.testing.assert_allclose(slope, slope[0], rtol=1e-12)
    # the prewarped integral gain: 2 tan(wz ts/2)
    assert abs(slope[0] - 2 * np.tan(np.pi * 20.0 * TS)) < 1e-12


def test_nyquist_pass_through(caplog):
    h = make([500.0])
    assert h.configured and any("zero_frequency[0] = 500 Hz" in m for m in warnings_of(caplog))
    assert drive(h, [[2.0], [2.0]]).ravel().tolist() == [2.0, 2.0]


@pytest.mark.parametrize("fz, text", [
    ([], "uut: property zero_frequency has 0 entries ([]), vector_size is 1"),
    ([1000.0], "uut: property zero_frequency[0] = 1000 Hz is above Nyquist"),
    ([0.0], "uut: property zero_frequency[0] = 0 must be positive"),
])
def test_bad_properties_fail_configure(fz, text):
    h = Harness(WeakIntegrators, {"zero_frequency": fz})
    assert not h.configured and h.comp.last_error.startswith(text)
