"""FILTERS::PID (ours)."""
import numpy as np
import pytest
from scipy import signal

from deployer.testing import Harness
from blocks.filters.pid import PID
from filters_support import TS, continuous_at, discrete_at, drive, prewarped


def make(kp, ki, kd, fd):
    return Harness(PID, {"vector_size": len(kp), "sampling_time": TS, "kp": kp, "ki": ki, "kd": kd,
                         "derivative_pole_frequency": fd})


def parts(kp, ki, kd, fd):
    """Independent: kp, the trapezoidal integral, the derivative prewarped at its pole."""
    wd = 2 * np.pi * fd
    return (signal.bilinear([ki], [1.0, 0.0], fs=1 / TS),
            prewarped([kd, 0.0], [1 / wd, 1.0], fd))


def test_time_response_is_the_sum_of_its_parts():
    g = dict(kp=[2.0, -1.0], ki=[30.0, 5.0], kd=[0.05, 0.002], fd=[80.0, 200.0])
    h = make(**g)
    x = np.random.default_rng(11).normal(size=(500, 2))
    y = drive(h, x)
    for i in range(2):
        (bi, ai), (bd, ad) = parts(*(g[k][i] for k in ("kp", "ki", "kd", "fd")))
        want = g["kp"][i] * x[:, i] + signal.lfilter(bi, ai, x[:, i]) + signal.lfilter(bd, ad, x[:, i])
        np.testing.assert_allclose(y[:, i], want, rtol=1e-12, atol=1e-12)


def test_derivative_matches_the_continuous_one_at_its_pole():
    kd, fd = 0.05, 80.0
    h = make([0.0], [0.0], [kd], [fd])
    wd = 2 * np.pi * fd
    hd = discrete_at(h.comp.b[0], h.comp.a[0], fd)
    assert abs(hd - continuous_at([kd, 0.0], [1 / wd, 1.0], fd)) < 1e-9
    assert abs(hd - kd * wd * (0.5 + 0.5j)) < 1e-9


def test_integral_ramps_at_exactly_ki():
    h = make([0.0], [4.0], [0.0], [250.0])
    y = drive(h, np.full((200, 1), 0.5))[:, 0]
    np.testing.assert_allclose(np.diff(y), 4.0 * 0.5 * TS, rtol=1e-9)


def test_proportional_only_is_a_gain():
    h = make([3.0], [0.0], [0.0], [100.0])
    x = np.random.default_rng(12).normal(size=(200, 1))
    np.testing.assert_allclose(drive(h, x), 3.0 * x, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("props, text", [
    ({"derivative_pole_frequency": [500.0]},
     "uut: property derivative_pole_frequency[0] = 500 Hz is at Nyquist (500 Hz at sampling_time 0.001 s): "
     "a PID needs it below Nyquist"),
    ({"derivative_pole_frequency": [900.0]}, "uut: property derivative_pole_frequency[0] = 900 Hz is above Nyquist"),
    ({"ki": [1.0, 2.0]}, "uut: property ki has 2 entries ([1, 2]), vector_size is 1"),
    ({"kd": [float("nan")]}, "uut: property kd[0] = nan is not a finite number"),
])
def test_bad_properties_fail_configure(props, text):
    base = {"kp": [1.0], "ki": [1.0], "kd": [0.0], "derivative_pole_frequency": [100.0]}
    h = Harness(PID, {**base, **props})
    assert not h.configured and h.comp.last_error.startswith(text)
