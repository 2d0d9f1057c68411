"""Sampled responses of state-space models against scipy's ZOH discretisation."""
from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.signal

from analysis.lti import sampled_response, zoh


def test_zoh_matches_scipy():
    rng = np.random.default_rng(0)
    a = rng.standard_normal((5, 5)) * 50
    b = rng.standard_normal((5, 2))
    phi, gamma = zoh(a, b, 1e-3)
    ref = scipy.signal.cont2discrete((a, b, np.eye(5), np.zeros((5, 2))), 1e-3, method="zoh")
    assert np.allclose(phi, ref[0], rtol=1e-12, atol=1e-14)
    assert np.allclose(gamma, ref[1], rtol=1e-12, atol=1e-16)
    big = a * 1e3                                  # large norm: scaling and squaring
    assert np.allclose(zoh(big, b, 1e-3)[0], scipy.linalg.expm(big * 1e-3), rtol=1e-10)


def test_response_of_a_double_integrator_with_delay():
    """1/s^2 behind a hold: T^2 (z + 1) / (2 (z - 1)^2), then z^-2."""
    ts = 1e-3
    a = np.array([[0.0, 1.0], [0.0, 0.0]])
    b = np.array([[0.0], [1.0]])
    c = np.array([[1.0, 0.0]])
    f = np.array([0.5, 10.0, 100.0, 400.0])
    z = np.exp(2j * np.pi * f * ts)
    expected = ts**2 * (z + 1) / (2 * (z - 1) ** 2) * z**-2
    assert np.allclose(sampled_response(a, b, c, ts, f, delay=2)[0, 0], expected, rtol=1e-9)
