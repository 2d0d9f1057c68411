"""The comparison band: below the cut-off, where the encoder's counts and not the effort
noise fill the residual, effort and model are low-passed once more, within the usable
stretches only.

Why: the cut-off (conditioning.py) follows the motion and the reversals, not the encoder.
A count's error is white, res^2/12 a sample; through the inertia's acceleration (and the
viscous friction's velocity) it puts (J^2 w^4 + b^2 w^2) res^2 / (6 fs) into the
residual's spectrum, which overtakes the flat effort noise at some f* (a coarse encoder at
a low rate: f* far below the cut-off, and the residual many times the noise: the noise
grows as cut-off^0.5, the counts' acceleration as cut-off^2.5). Above f* the log tells
effort noise and an unmodelled effect apart worse than below, whatever the states, so
both sides are compared below SPAN times f* only. The same linear filter on the effort
and on every column keeps the comparison exact, as the first one does.

Why within the usable stretches: a low-pass this slow would spread what happens at the
reversals (kept clear of for the first filter's settling only: Conditioning.transient)
far into the moves, and lowering the first cut-off would widen the reversals' exclusion
(derivatives.REVERSAL_BUDGET). Normalised convolution (the filtered weight * x over the
filtered weight, the weight 1 on usable samples and 0 elsewhere) averages usable samples
only. It is linear too, and the same for all. Near a stretch's end it averages one side
and keeps more of the counts' noise: stretches shorter than a period of the band gain
little.

f* comes from the residual of the richest model (selection.richest_model), read where
the filter reaches both ways and the counts' predicted share is small: the effort noise's
level there, where the prediction reaches it, is f*. The band found changes what the
level is read through, so it is read again until it settles. No encoder (a logged
velocity), or f* beyond the cut-off: no second filter.
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache

import numpy as np
from scipy import fft, ndimage, signal

from validate.conditioning import ORDER, Conditioning, zero_phase

SPAN = 1.0          # the comparison band's cut-off over f*
QUIET = 0.25        # spectrum bins whose predicted quantisation share is below this give the noise
ITERATIONS = 6      # readings of the level at most
INNER = 0.5         # periods of the band compared from a stretch's end: its level is read inside
HALF = 0.5          # the level is read below this share of the band compared
MIN_WEIGHT = 0.05   # samples whose filtered mask is below this are set to zero (far from any usable)


def quantisation_psd(cond: Conditioning, f: np.ndarray, res: float, inertia: float,
                     viscous: float = 0.0) -> np.ndarray:
    """One-sided PSD of the effort the counts' error makes through the inertia and the
    viscous friction (|J w^2 - i b w|^2 times res^2 / (6 fs)), before any filter."""
    w2 = (2.0 * np.pi * f) ** 2
    return (inertia**2 * w2**2 + viscous**2 * w2) * res**2 / (6.0 * cond.rate)


def _crossing(level: float, cond: Conditioning, res: float, inertia: float, viscous: float
              ) -> float:
    """[Hz] where quantisation_psd reaches ``level`` (a quadratic in w^2)."""
    k = level * 6.0 * cond.rate / res**2
    b2, j2 = viscous**2, inertia**2
    w2 = (-b2 + math.sqrt(b2 * b2 + 4.0 * j2 * k)) / (2.0 * j2)
    return math.sqrt(w2) / (2.0 * np.pi)


def band(cond: Conditioning, residual: np.ndarray, usable: np.ndarray, res: float,
         inertia: float, viscous: float = 0.0) -> float | None:
    """The comparison cut-off [Hz] of one band-limited segment of encoder step ``res``, from
    the ``residual`` on its ``usable`` samples, or None (no second filter).

    The gaps between the usable stretches leak the counts' power from above the band into
    its lower bins, and the ends of the stretches keep some: the level is read through the
    band found (until it settles), on the samples at least INNER periods from an end."""
    if not cond.filtered or cond.ripple or res <= 0.0 or inertia == 0.0 or not usable.any():
        return None
    fs = cond.rate / cond.step
    weight = usable.astype(float)
    nper = int(min(usable.size, 2 ** math.ceil(math.log2(max(16.0, 8.0 * fs / cond.motion_top)))))
    distance = ndimage.distance_transform_edt(np.concatenate([[False], usable, [False]]))[1:-1]
    cut = cond.cutoff
    for _ in range(ITERATIONS):
        x = residual if cut >= cond.cutoff else low_pass(residual, weight, cond, cut)
        # where the filter reaches both ways (near a stretch's end it keeps the counts' noise)
        inner = distance >= INNER * fs / cut
        if inner.sum() < nper:
            inner = usable
        x = np.where(inner, x - x[inner].mean(), 0.0)
        f, psd = signal.welch(x, fs=fs, nperseg=nper)
        inside = (f > 0.0) & (f <= HALF * cut)
        if not inside.any():
            break
        f, psd = f[inside], psd[inside] / float(np.mean(inner))
        _, h = signal.sosfreqz(cond.low_pass(), worN=f, fs=cond.rate)
        raw = psd / np.maximum(np.abs(h) ** 4, 1e-300)      # zero phase: |H|^2 in amplitude
        quiet = quantisation_psd(cond, f, res, inertia, viscous) < QUIET * raw
        if not quiet.any():
            break
        level = float(np.median(raw[quiet]))                # the effort noise's raw PSD
        new = min(SPAN * _crossing(level, cond, res, inertia, viscous), cond.cutoff)
        if abs(new - cut) <= 0.02 * cut:
            cut = new
            break
        cut = new
    return cut if cut < cond.cutoff else None


def low_pass(x: np.ndarray, weight: np.ndarray, cond: Conditioning, cut: float,
             norm: np.ndarray | None = None) -> np.ndarray:
    """``x`` (one segment, decimated) low-passed at ``cut`` over the samples of ``weight``
    (normalised convolution: the zero-phase Bessel of weight * x over that of weight, which
    ``norm`` may give). In the frequency domain, zero-padded: outside it is nothing usable."""
    den = smooth(weight, cond, cut) if norm is None else norm
    num = smooth(weight * x, cond, cut)
    return np.where(den > MIN_WEIGHT, num / np.maximum(den, MIN_WEIGHT), 0.0)


def smooth(x: np.ndarray, cond: Conditioning, cut: float) -> np.ndarray:
    """``x`` through the comparison band's zero-phase Bessel (both passes), zero-padded."""
    fs = cond.rate / cond.step
    pad = int(math.ceil(3.0 * fs / cut))
    size = fft.next_fast_len(x.size + 2 * pad, real=True)
    return fft.irfft(fft.rfft(x, size) * _power_response(fs, cut, size), size)[:x.size]


@lru_cache(maxsize=64)
def _power_response(fs: float, cut: float, size: int) -> np.ndarray:
    f = fft.rfftfreq(size, 1.0 / fs)
    _, h = signal.sosfreqz(signal.bessel(ORDER, cut, fs=fs, output="sos", norm="mag"),
                           worN=f, fs=fs)
    return np.abs(h) ** 2


@lru_cache(maxsize=64)
def variance_share(cond: Conditioning, cut: float) -> float:
    """Per-sample variance of filtered white noise after the second filter over before."""
    fs = cond.rate / cond.step
    f = np.linspace(0.0, fs / 2.0, 4097)
    _, h1 = signal.sosfreqz(cond.low_pass(), worN=f, fs=cond.rate)
    _, h2 = signal.sosfreqz(signal.bessel(ORDER, cut, fs=fs, output="sos", norm="mag"),
                            worN=f, fs=fs)
    p1 = np.abs(h1) ** 4
    return float(np.sum(p1 * np.abs(h2) ** 4) / np.sum(p1))


def compared_states(states, residual: np.ndarray, inertia: float, viscous: float = 0.0):
    """``states`` (derivatives.States) with their comparison bands, from the ``residual`` of
    the richest model, and their effort through them."""
    usable = states.usable
    cuts = [band(cond, residual[seg], usable[seg], cond.quantum, abs(inertia), abs(viscous))
            for seg, cond in zip(states.segments, states.conditioning)]
    if all(c is None for c in cuts):
        return states
    out = replace(states, comparison=tuple(cuts), splines={})
    return replace(out, u=out.compared(states.u), splines={})
