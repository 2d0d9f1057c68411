"""Noise level and significance: when a smaller residual is more than fitted noise."""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

from validate.conditioning import white_level
from validate.derivatives import States

ALPHA = 1e-3          # significance level of one candidate's test
MIN_GAIN = 0.02       # and it must shrink the rms residual by at least 2 %
STRUCTURE_RATIO = 1.5  # residual variance over white-noise variance that counts as structure


def rms(x: np.ndarray) -> float:
    """Root mean square of an array (0 for an empty one)."""
    return float(np.sqrt(np.mean(x**2))) if x.size else 0.0


def noise_variance(residual: np.ndarray, states: States, mask: np.ndarray) -> float:
    """The per-sample variance of the effort noise: the states' fixed level where there is
    one (see test_variance), else estimated from ``residual`` (residual_noise)."""
    if states.test_noise is not None:
        return states.test_noise / states.inflation
    return residual_noise(residual, states, mask)


def residual_noise(residual: np.ndarray, states: States, mask: np.ndarray) -> float:
    """Estimate the per-sample variance of the effort noise in a residual from its second
    differences (on a band-limited log: from its spectrum above the motion's band,
    conditioning.white_level).

    The second difference of white noise has variance 6*sigma^2, while a slowly
    varying structure (an effect still unmodelled) hardly contributes, so this
    estimate does not grow with what remains to be explained. On a band-limited
    log the noise went through the effort's filter and decimation; the ratio for
    white noise through that chain (conditioning.Conditioning.d2_gain) takes the 6's
    place, and the result is the filtered noise's variance per sample.
    """
    total, expected, variance = 0.0, 0.0, 0.0
    white, white_weight = 0.0, 0
    conds = states.conditioning or (None,) * len(states.segments)
    for seg, cond in zip(states.segments, conds):
        r = residual[seg]
        m = mask[seg]
        if cond is not None and cond.filtered:
            level, weight = white_level(cond, r, m)
            white += level * cond.variance_gain * weight
            white_weight += weight
            continue
        both = m[2:] & m[1:-1] & m[:-2]
        d2 = (r[2:] - 2.0 * r[1:-1] + r[:-2])[both]
        gain = cond.d2_gain if cond is not None else 6.0
        total += float(d2 @ d2)
        expected += gain * d2.size
        variance += (cond.variance_gain if cond is not None else 1.0) * gain * d2.size
    parts, weights = [], []
    if expected:
        parts.append(total / expected * (variance / expected))
        weights.append(expected / 6.0)
    if white_weight:
        parts.append(white / white_weight)
        weights.append(white_weight)
    return float(np.average(parts, weights=weights)) if parts else 0.0


def test_variance(residual: np.ndarray, states: States, mask: np.ndarray) -> float:
    """The noise level the significance tests use: per-sample variance times the filtered
    noise's low-frequency excess (States.inflation; 1 for white noise). A slowly varying
    column fitted to band-limited noise picks up its low-frequency power, not its variance.

    On a band-limited log the level is fixed for the whole diagnosis (States.test_noise):
    inside the band, noise and an unmodelled effect share every frequency, and only the
    residual of a model that has the effects can show the noise."""
    if states.test_noise is not None:
        return states.test_noise
    return residual_noise(residual, states, mask) * states.inflation


def p_value(rss_before: float, rss_after: float, dof: int, noise_var: float) -> float:
    """Chance that pure noise lowers the rss by this much with ``dof`` more parameters."""
    if dof <= 0 or noise_var <= 0.0:
        return 0.0 if rss_after < rss_before else 1.0
    return float(stats.chi2.sf((rss_before - rss_after) / noise_var, dof))


def gain(rss_before: float, rss_after: float) -> float:
    """Relative reduction of the rms residual: 1 - rms_after / rms_before."""
    if rss_before <= 0.0:
        return 0.0
    return 1.0 - math.sqrt(max(rss_after, 0.0) / rss_before)


def significant(rss_before: float, rss_after: float, dof: int, noise_var: float) -> bool:
    """Tell whether the improvement is both statistically and practically significant."""
    return (p_value(rss_before, rss_after, dof, noise_var) < ALPHA
            and gain(rss_before, rss_after) >= MIN_GAIN)


def structure_ratio(residual: np.ndarray, states: States, mask: np.ndarray) -> float:
    """Residual variance over its white-noise variance: about 1 when only noise is left."""
    r = residual[mask]
    noise = noise_variance(residual, states, mask)
    if noise <= 0.0:
        return math.inf if float(r @ r) > 0.0 else 1.0
    return float(np.mean(r**2)) / noise
