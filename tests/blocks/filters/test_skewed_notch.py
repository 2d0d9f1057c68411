"""FILTERS::SkewedNotch."""
import numpy as np
import pytest
from scipy import signal

from deployer.testing import Harness
from blocks.filters.skewed_notch import SkewedNotch
from filters_support import TS, continuous_at, discrete_at, drive, prewarped, warnings_of


def proto(fz, dz, fp, dp):
    wz, wp = 2 * np.pi * fz, 2 * np.pi * fp
    return [1 / wz**2, 2 * dz / wz, 1.0], [1 / wp**2, 2 * dp / wp, 1.0]


def make(fz, dz, fp, dp):
    return Harness(SkewedNotch, {"vector_size": len(fz), "sampling_time": TS, "zero_frequency": fz,
                                 "zero_damping": dz, "pole_frequency": fp, "pole_damping": dp})


P = dict(fz=[35.0, 90.0, 35.0], dz=[0.0, 0.05, 0.02], fp=[35.0, 120.0, 20.0], dp=[0.5, 0.3, 0.7])


def test_response_at_the_prewarp_frequency_equals_the_continuous_filter():
    h = make(P["fz"], P["dz"], P["fp"], P["dp"])
    for i in range(3):
        args = [P[k][i] for k in ("fz", "dz", "fp", "dp")]
        fm = np.sqrt(args[0] * args[2])
        hd = discrete_at(h.comp.b[i], h.comp.a[i], fm)
        hc = continuous_at(*proto(*args), fm)
        assert abs(hd - hc) < 1e-9 * max(1.0, abs(hc))


def test_an_undamped_notch_removes_its_frequency_exactly():
    h = make([35.0], [0.0], [35.0], [0.5])
    assert abs(discrete_at(h.comp.b[0], h.comp.a[0], 35.0)) < 1e-9
    k = np.arange(3000)
    y = drive(h, np.sin(2 * np.pi * 35.0 * k * TS)[:, None])[:, 0]
    assert np.max(np.abs(y[-200:])) < 1e-6


def test_time_response_equals_lfilter():
    h = make(P["fz"], P["dz"], P["fp"], P["dp"])
    x = np.random.default_rng(7).normal(size=(500, 3))
    y = drive(h, x)
    for i in range(3):
        args = [P[k][i] for k in ("fz", "dz", "fp", "dp")]
        ref = signal.lfilter(*prewarped(*proto(*args), np.sqrt(args[0] * args[2])), x[:, i])
        np.testing.assert_allclose(y[:, i], ref, rtol=1e-12, atol=1e-12)


def test_nyquist_pass_through(caplog):
    h = make([500.0], [0.1], [500.0], [0.5])
    assert h.configured
    assert any("zero_frequency[0] = 500 Hz and property pole_frequency[0] = 500 Hz" in m
               for m in warnings_of(caplog))


@pytest.mark.parametrize("change, text", [
    ({"zero_damping": [-0.1]}, "uut: property zero_damping[0] = -0.1 must be at least 0"),
    ({"pole_damping": [0.5, 0.5]}, "uut: property pole_damping has 2 entries ([0.5, 0.5]), vector_size is 1"),
    ({"pole_frequency": [550.0]}, "uut: property pole_frequency[0] = 550 Hz is above Nyquist"),
    ({"zero_frequency": [-1.0]}, "uut: property zero_frequency[0] = -1 must be positive"),
])
def test_bad_properties_fail_configure(change, text):
    props = {"zero_frequency": [35.0], "zero_damping": [0.1], "pole_frequency": [35.0], "pole_damping": [0.5]}
    props.update(change)
    h = Harness(SkewedNotch, props)
    assert not h.configured and h.comp.last_error.startswith(text)
