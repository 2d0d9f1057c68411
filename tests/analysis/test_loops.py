"""Margins from an FRF against python-control's analytic values for the same transfer
function, and the decentralised MIMO criterion (eqs. 2.17-2.19)."""
from __future__ import annotations

import math

import control
import numpy as np
import pytest

from analysis.errors import AnalysisError
from analysis.loops import differentiator, mimo_check, siso_margins

TWO_PI = 2 * math.pi


def _frf(sys: control.TransferFunction, f: np.ndarray) -> np.ndarray:
    return np.asarray(sys(np.exp(2j * np.pi * f * sys.dt)) if sys.dt else sys(2j * np.pi * f)).ravel()


def _analytic(sys: control.TransferFunction) -> tuple[float, float, float, float, float]:
    """python-control's margins; the gain margin the one above 0 dB (how far the gain may
    grow), as ours: python-control picks the one nearest 0 dB, which for a conditionally
    stable loop is the low-frequency crossing."""
    _, pm, sm, _, wp, _ = control.stability_margins(sys, method="poly")
    gms, _, _, w180s, _, _ = control.stability_margins(sys, returnall=True, method="poly")
    up = np.asarray(gms) > 1
    k = np.flatnonzero(up)[np.argmin(np.asarray(gms)[up])]
    return float(gms[k]), pm, sm, wp / TWO_PI, float(w180s[k]) / TWO_PI


def test_continuous_loop_margins_match_python_control():
    """A mass with a PID-type controller and a 2 ms delay (Pade, the same in both)."""
    s = control.tf("s")
    plant = 1 / (70 * s**2 + 5 * s)
    ctrl = 2.0e4 * (s / (TWO_PI * 2) + 1) / (s / (TWO_PI * 20) + 1) * (s + TWO_PI * 1) / s \
        / ((s / (TWO_PI * 200)) ** 2 + 1.4 * s / (TWO_PI * 200) + 1)
    num, den = control.pade(2e-3, 3)
    loop = plant * ctrl * control.tf(num, den)
    gm, pm, sm, wc_hz, w180_hz = _analytic(loop)
    f = np.arange(0.25, 500.0, 0.25)          # as a measured FRF: 0.25 Hz resolution
    m = siso_margins(f, _frf(loop, f))
    assert m.bandwidth == pytest.approx(wc_hz, rel=2e-3)
    assert m.phase_margin == pytest.approx(pm, abs=0.1)
    assert m.phase_margin_at == pytest.approx(wc_hz, rel=2e-3)
    assert m.gain_margin_db == pytest.approx(20 * math.log10(gm), abs=0.05)
    assert m.gain_margin_at == pytest.approx(w180_hz, rel=2e-3)
    assert m.stability_margin == pytest.approx(sm, rel=2e-3)
    assert m.modulus_margin_db == pytest.approx(-20 * math.log10(sm), abs=0.02)
    assert len(m.crossovers) == 1


def test_discrete_loop_margins_match_python_control():
    """Thesis table 2.1's x controller (Tustin, 1 kHz) on a discretised 70 kg velocity
    plant with two samples of delay: discrete transfer functions on both sides."""
    ts = 1e-3
    s = control.tf("s")
    wz, wp = TWO_PI * 30, TWO_PI * 200
    ctrl = control.sample_system(180 * (s + wz) / s / ((s / wp) ** 2 + 1.4 * s / wp + 1), ts,
                                 method="bilinear", prewarp_frequency=wp)
    plant = control.sample_system(1 / (70 * s + 2), ts, method="zoh") * control.tf([1], [1, 0, 0], ts)
    loop = plant * ctrl
    gm, pm, sm, wc_hz, w180_hz = _analytic(loop)
    f = np.arange(0.125, 500.0, 0.125)
    m = siso_margins(f, _frf(loop, f))
    assert m.bandwidth == pytest.approx(wc_hz, rel=2e-3)
    assert m.phase_margin == pytest.approx(pm, abs=0.1)
    assert m.gain_margin_db == pytest.approx(20 * math.log10(gm), abs=0.05)
    assert m.modulus_margin_db == pytest.approx(-20 * math.log10(sm), abs=0.02)


def test_several_crossovers_give_the_first_as_bandwidth_and_the_worst_phase_margin():
    s = control.tf("s")
    # a resonance above the first crossover makes |L| cross 1 three times
    loop = 30 / (s * (s + 10)) * (s**2 + 2 * 0.02 * 60 * s + 60**2) / (s**2 + 2 * 0.01 * 40 * s + 40**2) \
        * (s / 100 + 1) / (s / 300 + 1)
    f = np.geomspace(0.05, 100.0, 6000)
    m = siso_margins(f, _frf(loop, f))
    _, pm_all, _, _, wc_all, _ = control.stability_margins(loop, returnall=True, method="poly")
    assert len(m.crossovers) == len(wc_all) >= 3
    assert m.bandwidth == pytest.approx(min(wc_all) / TWO_PI, rel=1e-3)
    assert m.phase_margin == pytest.approx(min(pm_all), abs=0.2)


def test_differentiator_is_the_backward_difference():
    ts = 1e-3
    f = np.array([1.0, 50.0, 499.0])
    d = control.tf([1, -1], [1, 0], ts) * (1 / ts)
    assert np.allclose(differentiator(f, ts), _frf(d, f))


def test_too_few_points_are_refused():
    with pytest.raises(AnalysisError, match="fewer than 4"):
        siso_margins(np.array([1.0, 2.0]), np.array([1.0, 0.5]))


def _plants(f: np.ndarray, coupling: float) -> tuple[np.ndarray, np.ndarray]:
    s = 2j * np.pi * f
    p1 = 1 / (10 * s)
    p = np.array([[p1, coupling * p1], [coupling * p1, 2 * p1]])
    c = np.array([200 * (1 + 2 * np.pi * 5 / s), 400 * (1 + 2 * np.pi * 5 / s)])
    return p, c


def test_mimo_criterion_holds_for_weak_coupling_and_fails_for_strong():
    f = np.geomspace(0.1, 200, 400)
    p, c = _plants(f, 0.0)
    check = mimo_check(f, p, c)
    assert check.satisfied() and np.allclose(check.mu_upper, 0.0)
    p, c = _plants(f, 0.1)
    weak = mimo_check(f, p, c)
    assert weak.satisfied()
    # E_T = [[0, 0.05], [0.1, 0]] at every frequency: mu = sqrt(0.05 * 0.1)
    assert np.allclose(weak.mu_upper, math.sqrt(0.005), rtol=1e-6)
    # sigma_max(T~) of the two loops, computed by hand
    l1, l2 = p[0, 0] * c[0], p[1, 1] * c[1]
    assert np.allclose(weak.sigma_t, np.maximum(np.abs(l1 / (1 + l1)), np.abs(l2 / (1 + l2))))
    strong = mimo_check(f, *_plants(f, 1.9))
    assert not strong.satisfied()
    worst, at = strong.worst()
    assert worst > 1 and f[0] <= at <= f[-1]


def test_mimo_criterion_needs_a_square_plant():
    f = np.array([1.0, 2.0])
    with pytest.raises(AnalysisError, match="square plant"):
        mimo_check(f, np.ones((2, 3, 2)), np.ones((2, 2)))
