"""RGA and RGA number (thesis eqs. 2.12-2.14) against their textbook properties."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from budget import examples

from analysis.errors import AnalysisError
from analysis.rga import rga, rga_number, transform


def _random(n: int, nf: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.standard_normal((n, n, nf)) + 1j * rng.standard_normal((n, n, nf))


def test_a_diagonal_plant_has_rga_identity_and_rga_number_zero():
    p = np.zeros((3, 3, 4), dtype=complex)
    for i in range(3):
        p[i, i] = [1.0, 2j, -3.0, 0.5 + 0.5j]
    assert np.allclose(rga(p), np.eye(3)[:, :, None])
    assert np.allclose(rga_number(p), 0.0)


def test_two_by_two_has_the_closed_form():
    """lambda_11 = 1 / (1 - p12 p21 / (p11 p22)) (Skogestad & Postlethwaite, 3.4)."""
    p = _random(2, 6, 0)
    lam = rga(p)
    expected = 1.0 / (1.0 - p[0, 1] * p[1, 0] / (p[0, 0] * p[1, 1]))
    assert np.allclose(lam[0, 0], expected)
    assert np.allclose(lam[1, 1], expected)
    assert np.allclose(lam[0, 1], 1 - expected)
    assert np.allclose(rga_number(p), 2 * np.abs(1 - expected) + 2 * np.abs(1 - expected))


@settings(max_examples=examples(25), deadline=None)
@given(st.integers(2, 4), st.integers(0, 10_000))
def test_rows_and_columns_sum_to_one_and_scaling_does_not_matter(n, seed):
    p = _random(n, 3, seed)
    lam = rga(p)
    assert np.allclose(lam.sum(axis=0), 1.0)
    assert np.allclose(lam.sum(axis=1), 1.0)
    rng = np.random.default_rng(seed + 1)
    d1, d2 = np.diag(rng.uniform(0.1, 10, n)), np.diag(rng.uniform(0.1, 10, n))
    assert np.allclose(rga(transform(p, d1, d2)), lam)       # independent of units


def test_transform_is_left_p_right_per_frequency():
    p = _random(4, 5, 3)
    left = np.random.default_rng(1).standard_normal((3, 4))
    right = np.random.default_rng(2).standard_normal((4, 3))
    out = transform(p, left, right)
    assert out.shape == (3, 3, 5)
    assert np.allclose(out[:, :, 2], left @ p[:, :, 2] @ right)
    assert np.allclose(transform(p, None, None), p)


def test_wrong_sizes_are_named():
    p = _random(4, 2, 0)
    with pytest.raises(AnalysisError, match="output transformation is 3 x 3, the plant has 4 outputs"):
        transform(p, np.eye(3), None)
    with pytest.raises(AnalysisError, match="input transformation is 3 x 3, the plant has 4 inputs"):
        transform(p, None, np.eye(3))
    with pytest.raises(AnalysisError, match="square plant"):
        rga(p[:3])


def test_a_singular_plant_gives_nan_not_an_exception():
    p = np.ones((2, 2, 1), dtype=complex)
    assert np.isnan(rga_number(p)).all()
