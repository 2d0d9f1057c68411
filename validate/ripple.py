"""Find candidate ripple periods: the residual's spectrum over position, not time."""

from __future__ import annotations

import numpy as np

MIN_BIN_SAMPLES = 3       # average at least this many samples per position bin
MAX_BINS = 4096
MIN_CYCLES = 3.0          # a ripple repeats at least this often over the travelled range


def period_brackets(q: np.ndarray, residual: np.ndarray, peaks: int = 3) -> list[tuple[float, float]]:
    """Return search brackets around the strongest spatial periods of ``residual(q)``.

    The residual is averaged in uniform position bins (so the time spent at a
    position does not matter), detrended and Hann-windowed; the periodogram's
    peaks between MIN_CYCLES over the range and four bins are returned, each
    widened by one frequency bin on both sides.
    """
    lo, hi = float(np.min(q)), float(np.max(q))
    span = hi - lo
    bins = int(min(MAX_BINS, q.size // MIN_BIN_SAMPLES))
    if span <= 0.0 or bins < 32:
        return []
    edges = np.linspace(lo, hi, bins + 1)
    which = np.clip(np.searchsorted(edges, q, side="right") - 1, 0, bins - 1)
    counts = np.bincount(which, minlength=bins)
    sums = np.bincount(which, weights=residual, minlength=bins)
    centres = 0.5 * (edges[:-1] + edges[1:])
    filled = counts > 0
    if filled.sum() < 32:
        return []
    profile = np.interp(centres, centres[filled], sums[filled] / counts[filled])
    profile = profile - np.polyval(np.polyfit(centres, profile, 2), centres)
    power = np.abs(np.fft.rfft(profile * np.hanning(bins))) ** 2
    k = np.arange(power.size)
    allowed = (k >= MIN_CYCLES) & (k <= bins / 4)
    if not allowed.any():
        return []
    order = [int(i) for i in np.argsort(power * allowed)[::-1] if allowed[i]]
    chosen: list[int] = []
    for i in order:
        if all(abs(i - j) > 2 for j in chosen):
            chosen.append(i)
        if len(chosen) == peaks:
            break
    return [(span / (i + 1.0), span / max(i - 1.0, 0.5)) for i in chosen]
