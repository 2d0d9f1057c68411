"""FILTERS::LeadLag."""
import numpy as np
import pytest
from scipy import signal

from deployer.testing import Harness
from blocks.filters.lead_lag import LeadLag
from filters_support import TS, continuous_at, discrete_at, drive, prewarped, warnings_of


def proto(fz, fp):
    return [1 / (2 * np.pi * fz), 1.0], [1 / (2 * np.pi * fp), 1.0]


def make(fz, fp):
    return Harness(LeadLag, {"vector_size": len(fz), "sampling_time": TS,
                             "zero_frequency": fz, "pole_frequency": fp})


def test_golden_coefficients():
    h = make([15.0], [50.0])
    np.testing.assert_allclose(h.comp.b[0], [3.015894, -2.743803], atol=1e-6, rtol=0)
    np.testing.assert_allclose(h.comp.a[0], [1, -0.727909], atol=1e-6, rtol=0)


def test_response_at_the_phase_peak_equals_the_continuous_filter():
    fz, fp = [15.0, 3.3, 80.0], [50.0, 30.0, 20.0]  # two leads and a lag
    h = make(fz, fp)
    for i in range(3):
        fm = np.sqrt(fz[i] * fp[i])
        hd = discrete_at(h.comp.b[i], h.comp.a[i], fm)
        hc = continuous_at(*proto(fz[i], fp[i]), fm)
        assert abs(hd - hc) < 1e-12 * abs(hc)
        assert abs(abs(hd) - np.sqrt(fp[i] / fz[i])) < 1e-9  # |H| = sqrt(wp/wz) there


def test_time_response_equals_lfilter():
    fz, fp = [15.0, 3.3], [50.0, 30.0]
    h = make(fz, fp)
    x = np.random.default_rng(5).normal(size=(500, 2))
    y = drive(h, x)
    for i in range(2):
        ref = signal.lfilter(*prewarped(*proto(fz[i], fp[i]), np.sqrt(fz[i] * fp[i])), x[:, i])
        np.testing.assert_allclose(y[:, i], ref, rtol=1e-12, atol=1e-12)


def test_pole_alone_at_nyquist_is_an_ordinary_lead(caplog):
    h = make([15.0], [500.0])
    assert h.configured and not warnings_of(caplog)
    assert abs(discrete_at(h.comp.b[0], h.comp.a[0], np.sqrt(7500)) -
               continuous_at(*proto(15.0, 500.0), np.sqrt(7500))) < 1e-9


def test_both_at_nyquist_is_a_pass_through_naming_both(caplog):
    h = make([500.0], [500.0])
    assert h.configured
    assert any("zero_frequency[0] = 500 Hz and property pole_frequency[0] = 500 Hz" in m
               for m in warnings_of(caplog))
    assert drive(h, [[1.5]]).item() == 1.5


@pytest.mark.parametrize("fz, fp, text", [
    ([15.0], [50.0, 1.0], "uut: property pole_frequency has 2 entries ([50, 1]), vector_size is 1"),
    ([15.0], [700.0], "uut: property pole_frequency[0] = 700 Hz is above Nyquist"),
    ([-15.0], [50.0], "uut: property zero_frequency[0] = -15 must be positive"),
])
def test_bad_properties_fail_configure(fz, fp, text):
    h = Harness(LeadLag, {"zero_frequency": fz, "pole_frequency": fp})
    assert not h.configured and h.comp.last_error.startswith(text)
