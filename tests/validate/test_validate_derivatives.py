"""States from quantised positions: band-limited on fast logs, at the noise floor on nominal
data, zero phase; segments at time gaps, standstill deadband, slow logs by Savitzky-Golay."""

from dataclasses import replace

import numpy as np
import pytest

from validate.axis import diagnose_axis
from validate.conditioning import conditioned_like
from validate.data import AxisData
from validate.derivatives import estimate_states, split_segments
from validate.family import TUNING, draw_case

FAMILY = replace(TUNING, duration=(8.0, 8.0))


@pytest.mark.parametrize("rate, resolution", [(500.0, 1e-3), (4000.0, 1e-5), (1000.0, 1 / 16000)])
def test_the_nominal_residual_is_at_the_effort_noise_floor(rate, resolution):
    """Item 1 of issue 13: on data of the nominal model itself, whatever the encoder and rate,
    the residual is the effort noise in the band compared (not differentiation noise)."""
    case = draw_case(FAMILY, 7, (), rate=rate, resolution=resolution)
    report, selection, states = diagnose_axis(case.data, case.nominal)
    floor = conditioned_like(states, case.sim.noise)[selection.fit_mask]
    ratio = report["nominal"]["rms"] / np.sqrt(np.mean(floor**2))
    assert ratio < 2.0, (ratio, report["data"]["conditioning"])
    assert report["data"]["noise_rms"] == pytest.approx(np.sqrt(np.mean(floor**2)), rel=1.0)
    assert report["data"]["conditioning"][0]["cutoff_hz"] < rate / 20


def test_band_limited_states_have_no_lag():
    case = draw_case(FAMILY, 2, (), rate=2000.0, resolution=1e-4)
    states = estimate_states(case.data)
    true_qd = np.interp(states.t, case.data.t, case.sim.qd)
    v = np.nonzero(states.valid)[0]
    errors = [np.std(np.roll(states.qd, k)[v] - true_qd[v]) for k in (-1, 0, 1)]
    assert int(np.argmin(errors)) == 1


def test_slow_logs_keep_their_rate():
    # 50 Hz rows of a 1 Hz motion: nothing to decimate, Savitzky-Golay as before
    t = np.arange(0.0, 30.0, 0.02)
    q = np.round(np.sin(2 * np.pi * 0.3 * t) / 1e-4) * 1e-4
    states = estimate_states(AxisData(t=t, u=np.zeros_like(t), q=q))
    assert not any(c.filtered for c in states.conditioning) and states.n == t.size
    assert states.windows[0] > 0


def test_split_at_gaps_with_different_sample_times():
    t = np.concatenate([np.arange(0, 1, 0.01), 3 + np.arange(0, 5, 0.1), 10 + np.arange(0, 1, 0.01)])
    segments = split_segments(t)
    assert [(s.start, s.stop) for s in segments] == [(0, 100), (100, 150), (150, 250)]


def test_velocity_input_and_standstill():
    t = np.arange(0, 20, 0.01)
    qd = np.where(t < 10, 0.0, 2.0) + np.random.default_rng(0).normal(0, 0.01, t.size) * (t >= 10)
    states = estimate_states(AxisData(t=t, u=np.zeros_like(t), qd=qd))
    assert states.q is None
    assert not states.moving[(states.t > 1) & (states.t < 9)].any()
    assert states.moving[states.t > 11].all()
    assert not states.usable[(states.t > 9.9) & (states.t < 10.1)].any()
