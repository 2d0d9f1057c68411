"""The two-mass drive-train fit: exact on a model, robust to the band and the delay."""
from __future__ import annotations

import numpy as np
import pytest

from analysis.errors import AnalysisError
from analysis.identify import TwoMass, fit_two_mass
from analysis.lti import sampled_response

TS = 1e-3


def _model(ja=2.82e-3, jb=5.33e-3, k=13.47, c=0.25, delay=2, f=None):
    truth = TwoMass(ja, jb, k, c, delay, 0.0)
    a, b, cc = truth.state_space()
    return truth, sampled_response(a, b, cc, TS, f, delay)[0, 0]


@pytest.mark.parametrize("band", [(2.0, 400.0), (6.0, 200.0), (1.0, 100.0)])
def test_exact_data_gives_back_the_model(band):
    f = np.arange(band[0], band[1], 1.0)
    truth, p = _model(f=f)
    fit = fit_two_mass(f, p, TS)
    assert fit.delay == 2
    assert fit.antiresonance == pytest.approx(truth.antiresonance, rel=1e-4)   # 8.0 Hz
    assert fit.resonance == pytest.approx(truth.resonance, rel=1e-4)           # 13.6 Hz
    assert fit.k == pytest.approx(13.47, rel=1e-3)
    assert fit.rms_error_db < 1e-6


def test_noisy_data_still_locates_the_compliance():
    f = np.arange(2.0, 150.0, 1.0)
    truth, p = _model(delay=3, c=0.1, f=f)
    rng = np.random.default_rng(0)
    noisy = p * np.exp(0.05 * rng.standard_normal(f.size) + 0.05j * rng.standard_normal(f.size))
    fit = fit_two_mass(f, noisy, TS)
    assert fit.delay == 3
    assert fit.antiresonance == pytest.approx(truth.antiresonance, rel=0.03)


def test_a_plant_without_two_mass_lines_is_refused():
    f = np.arange(2.0, 100.0, 1.0)
    s = 2j * np.pi * f
    with pytest.raises(AnalysisError, match="not heavier at low"):
        fit_two_mass(f, 1 / (0.01 * s**2) / (s / 100 + 1), TS)   # lighter at low f
    with pytest.raises(AnalysisError, match="too few"):
        fit_two_mass(f[:5], 1 / (0.01 * s[:5] ** 2), TS)
