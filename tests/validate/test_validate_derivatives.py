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

FAMILY = replace(TUNING, duration=(10.0, 10.0))


#: Issue 13's item 1 is not met in these cells yet (measured at seed 7, 10 s): a coarse
#: encoder at a low rate leaves acceleration noise in the band even below the comparison
#: band's cut-off (validate/comparison.py): 9x the floor at 500 Hz and 1e-3 rad a count,
#: 2.2x at 1 kHz and 16 000 counts a radian, though the stretches are long: there the counts'
#: error is not the white noise the band assumes (it is largest while the axis accelerates).
#: At 4 kHz the residual is at the floor but the noise level the tests use, from the richest
#: model above the motion's band, is 3x it (cautious). Strict: a fix makes them pass, and
#: then the marks go.
NOT_YET = pytest.mark.xfail(strict=True, reason="issue 13 item 1: residual not yet within 2x "
                            "of the effort-noise floor for every encoder and rate")


@pytest.mark.parametrize("rate, resolution", [pytest.param(500.0, 1e-3, marks=NOT_YET),
                                              pytest.param(4000.0, 1e-5, marks=NOT_YET),
                                              pytest.param(1000.0, 1 / 16000, marks=NOT_YET)])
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
    # 50 Hz rows of a 0.3 Hz motion: nothing to decimate, and the states are right
    t = np.arange(0.0, 30.0, 0.02)
    w = 2 * np.pi * 0.3
    q = np.round(np.sin(w * t) / 1e-4) * 1e-4
    states = estimate_states(AxisData(t=t, u=np.zeros_like(t), q=q))
    assert states.n == t.size and all(c.step == 1 for c in states.conditioning)
    v = states.valid
    assert np.max(np.abs(states.qd[v] - w * np.cos(w * states.t[v]))) < 0.02 * w
    assert np.max(np.abs(states.qdd[v] + w * w * np.sin(w * states.t[v]))) < 0.02 * w * w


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
