"""Bounds of the structured singular value for a diagonal (complex scalar) structure."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from budget import examples

from analysis.mu import mu_bounds, mu_lower, mu_upper, mu_upper_all


def _random(n: int, nf: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.standard_normal((n, n, nf)) + 1j * rng.standard_normal((n, n, nf))


def test_rank_one_matrix_has_mu_sum_of_products():
    """mu(a b^T) for complex diagonal perturbations = sum_i |a_i b_i| (Packard & Doyle)."""
    rng = np.random.default_rng(0)
    a = rng.standard_normal(4) + 1j * rng.standard_normal(4)
    b = rng.standard_normal(4) + 1j * rng.standard_normal(4)
    e = np.outer(a, b)
    expected = np.sum(np.abs(a * b))
    assert mu_upper(e)[0] == pytest.approx(expected, rel=1e-6)
    assert mu_lower(e)[0] == pytest.approx(expected, rel=1e-6)


def test_two_by_two_off_diagonal_has_mu_sqrt_of_product():
    e = np.array([[0.0, 3.0 + 1j], [0.5j, 0.0]])
    expected = np.sqrt(abs(e[0, 1] * e[1, 0]))
    low, up = mu_bounds(e[:, :, None])
    assert up[0] == pytest.approx(expected, rel=1e-7)
    assert low[0] == pytest.approx(expected, rel=1e-7)
    # much smaller than sigma_max: the scaling matters
    assert np.linalg.norm(e, 2) > 2 * expected


@settings(max_examples=examples(15), deadline=None)
@given(st.integers(2, 3), st.integers(0, 10_000))
@example(3, 246)    # the upper bound's gradient descent stopped at a kink, 0.2 % high
@example(3, 3999)
def test_for_up_to_three_blocks_the_bounds_meet(n, seed):
    """For at most three complex blocks the D-scaled upper bound equals mu (Doyle 1982)."""
    e = _random(n, 4, seed)
    low, up = mu_bounds(e)
    assert np.all(low <= up * (1 + 1e-9))
    # equal in exact arithmetic; numerically the upper bound's minimum is nonsmooth where
    # the top singular value is repeated (where they do not meet, it is searched again
    # without its gradient), and the lower bound is a local maximum
    assert np.allclose(low, up, rtol=1e-5)   # 7e-7 at worst over 800 seeds
    spectral = np.max(np.abs(np.linalg.eigvals(np.moveaxis(e, -1, 0))), axis=1)
    sigma = np.linalg.norm(np.moveaxis(e, -1, 0), 2, axis=(1, 2))
    assert np.all(spectral <= up * (1 + 1e-9)) and np.all(up <= sigma * (1 + 1e-9))


def test_four_blocks_lower_below_upper():
    e = _random(4, 8, 7)
    low, up = mu_bounds(e)
    assert np.all(low <= up * (1 + 1e-9))
    assert np.all(up <= 1.05 * low)            # typically tight, never far apart here


def test_batched_upper_bound_agrees_with_the_single_one():
    e = _random(3, 12, 11)
    batched = mu_upper_all(e)
    single = [mu_upper(e[:, :, k])[0] for k in range(12)]
    assert np.allclose(batched, single, rtol=1e-6)


def test_lower_bound_only_where_asked_and_nan_for_bad_data():
    e = _random(3, 5, 2)
    e[0, 1, 3] = np.nan
    low, up = mu_bounds(e, lower_at=np.array([0, 3]))
    assert np.isfinite(low[0]) and np.isnan(low[1]) and np.isnan(low[3])
    assert np.isnan(up[3]) and np.isfinite(up[4])


def test_scalar_block_is_the_magnitude():
    e = np.array([[[2.0 - 1j, 0.5]]])
    low, up = mu_bounds(e)
    assert np.allclose(up, np.abs(e[0, 0])) and np.allclose(low, np.abs(e[0, 0]))
