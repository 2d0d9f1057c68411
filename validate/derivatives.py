"""Robust states (position, velocity, acceleration) from a noisy, quantised axis log.

Why Savitzky-Golay: a cubic Savitzky-Golay filter differentiates with zero phase
(a causal low-pass would delay the states and show up as a spurious time_delay),
and it is maximally flat in its pass band, so inside the signal band the
derivatives are nearly unbiased (a biased acceleration reads as an inertia error).
Its window is chosen per segment to minimise the predicted mean square error of
the highest derivative: bias from the signal spectrum below the noise floor
crossing plus the noise gain times the white-noise floor (both from a Welch
spectrum). This adapts to encoder resolution and sample rate without a knob.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from validate.data import AxisData
from analysis.errors import InputError

POLYORDER = 3
MIN_SEGMENT = 21          # samples; shorter runs cannot be differentiated robustly
GAP_FACTOR = 2.5          # a time step this much longer than its neighbours starts a segment
MAX_DELAY_S = 0.25        # the time_delay search range is +- min(MAX_DELAY_S, MAX_DELAY_SAMPLES*dt)
MAX_DELAY_SAMPLES = 25
DEADBAND_SIGMAS = 3.0     # |velocity| below this many noise sigmas counts as standstill


@dataclass(frozen=True)
class States:
    """Smoothed states and effort, concatenated over segments, with the usable-sample mask."""

    t: np.ndarray
    u: np.ndarray
    q: np.ndarray | None
    qd: np.ndarray
    qdd: np.ndarray
    eps: np.ndarray            # per-sample velocity deadband for sign(qd)
    valid: np.ndarray          # samples away from segment edges
    segments: tuple[slice, ...]
    windows: tuple[int, ...]
    max_delay: float
    #: (fixed, a, b) gravity-effort columns replacing cos q and -sin q: the gravity effort is
    #: fixed + grav_a * a + grav_b * b (and ``u`` has the fixed part subtracted). The SERGIO
    #: torso sets them from its kinematics; None for the plain axis model.
    gravity_columns: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    @property
    def has_position(self) -> bool:
        """Tell whether an absolute position is known (needed by position-dependent terms)."""
        return self.q is not None

    @property
    def moving(self) -> np.ndarray:
        """Samples outside the velocity deadband."""
        return np.abs(self.qd) > self.eps

    @property
    def usable(self) -> np.ndarray:
        """Samples that fits and validations use.

        Valid (away from segment edges), moving (friction at standstill is
        anywhere within the stiction band and the sign of a velocity within the
        deadband is noise) and away from reversals (see away_from_reversals).
        """
        return self.valid & self.moving & away_from_reversals(
            self.t, self.qd, self.eps, self.segments, self.max_delay)

    @property
    def n(self) -> int:
        """Number of samples."""
        return int(self.t.size)


def away_from_reversals(t: np.ndarray, qd: np.ndarray, eps: np.ndarray,
                         segments: tuple[slice, ...], span: float) -> np.ndarray:
    """Samples whose sign of velocity stays the same within +- ``span`` seconds.

    Near a reversal (or a start or stop) friction is neither a clean step nor
    is the step's timing known to better than a sample, and a Coulomb step that
    moves by whole samples as the delay changes makes every fit ragged in the
    delay; so no fit uses samples within the delay search range of a reversal.
    """
    out = np.zeros(t.size, dtype=bool)
    sign = np.sign(qd) * (np.abs(qd) > eps)
    for seg in segments:
        s, ts = sign[seg], t[seg]
        change = np.nonzero(np.diff(s) != 0)[0]
        when = np.concatenate([[-np.inf], 0.5 * (ts[change] + ts[change + 1]), [np.inf]])
        after = np.searchsorted(when, ts)
        nearest = np.minimum(ts - when[after - 1], when[after] - ts)
        out[seg] = nearest > span
    return out


def split_segments(t: np.ndarray) -> list[slice]:
    """Split the time axis at gaps, so that concatenated runs are differentiated apart."""
    dt = np.diff(t)
    if dt.size == 0:
        return [slice(0, t.size)]
    left = np.concatenate([[dt[0]], dt[:-1]])
    right = np.concatenate([dt[1:], [dt[-1]]])
    neighbour = np.minimum(left, right)
    gaps = np.nonzero(dt > GAP_FACTOR * neighbour)[0]
    bounds = [0, *(int(g) + 1 for g in gaps), t.size]
    return [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:]) if b > a]


def _window_ladder(n: int) -> list[int]:
    ladder, w = [], 7
    while w <= max(7, n // 4):
        ladder.append(w)
        w = int(w * 1.25) | 1
    return ladder


def choose_window(x: np.ndarray, dt: float, deriv: int) -> int:
    """Pick the Savitzky-Golay window with the least predicted error of the ``deriv``-th derivative."""
    fs = 1.0 / dt
    f, psd = signal.welch(signal.detrend(x), fs=fs, nperseg=min(x.size, 4096))
    floor = float(np.median(psd[psd.size // 2:]))
    band = psd > 10.0 * floor
    band[0] = False
    # The signal band runs up from low frequencies; isolated bins above the floor an
    # octave beyond it are quantisation tones (a staircase is not white noise).
    edge = 0
    for i in np.nonzero(band)[0]:
        if f[i] <= 2.0 * max(f[edge], f[1]):
            edge = i
    band &= f <= f[edge]
    if floor <= 0.0:
        # Noise-free (or exactly constant) signal: the shortest window loses nothing.
        return 7
    df = f[1] - f[0]
    target = (1j * 2 * np.pi * f[band]) ** deriv
    excess = np.maximum(psd[band] - floor, 0.0)
    best_w, best_mse = 7, np.inf
    for w in _window_ladder(x.size):
        c = signal.savgol_coeffs(w, POLYORDER, deriv=deriv, delta=dt, use="dot")
        k = np.arange(w) - w // 2
        response = np.exp(1j * np.outer(2 * np.pi * f[band] / fs, k)) @ c
        bias = float(np.sum(np.abs(response - target) ** 2 * excess) * df)
        noise = floor * fs / 2.0 * float(np.sum(c**2))
        if bias + noise < best_mse:
            best_w, best_mse = w, bias + noise
    return best_w


def _smooth(x: np.ndarray, w: int, deriv: int, dt: float) -> np.ndarray:
    return signal.savgol_filter(x, w, POLYORDER, deriv=deriv, delta=dt, mode="interp")


def estimate_states(data: AxisData) -> States:
    """Differentiate each segment of the log and mark the samples usable for fitting."""
    n = data.t.size
    q = np.zeros(n) if data.q is not None else None
    qd, qdd, eps = np.zeros(n), np.zeros(n), np.zeros(n)
    valid = np.zeros(n, dtype=bool)
    segments, windows = [], []
    steps = np.diff(data.t)
    dt_all = float(np.median(steps))
    max_delay = min(MAX_DELAY_S, MAX_DELAY_SAMPLES * dt_all)
    for seg in split_segments(data.t):
        length = seg.stop - seg.start
        if length < MIN_SEGMENT:
            continue
        dt = float(np.median(np.diff(data.t[seg])))
        if data.qd is not None:
            w = min(choose_window(data.qd[seg], dt, 1), length - (1 - length % 2))
            raw = data.qd[seg]
            qd[seg] = _smooth(raw, w, 0, dt)
            qdd[seg] = _smooth(raw, w, 1, dt)
            noise_gain = np.linalg.norm(signal.savgol_coeffs(w, POLYORDER, deriv=0))
            sigma_raw = float(np.std(raw - qd[seg]))
            if q is not None:
                q[seg] = _smooth(data.q[seg], w, 0, dt)
        else:
            raw = data.q[seg]
            w = min(choose_window(raw, dt, 2), length - (1 - length % 2))
            q[seg] = _smooth(raw, w, 0, dt)
            qd[seg] = _smooth(raw, w, 1, dt)
            qdd[seg] = _smooth(raw, w, 2, dt)
            noise_gain = np.linalg.norm(signal.savgol_coeffs(w, POLYORDER, deriv=1, delta=dt))
            sigma_raw = float(np.std(raw - q[seg]))
        eps[seg] = DEADBAND_SIGMAS * sigma_raw * noise_gain
        margin = max(w // 2, int(np.ceil(max_delay / dt)) + 1)
        if length > 2 * margin:
            valid[seg.start + margin: seg.stop - margin] = True
        segments.append(seg)
        windows.append(w)
    if not segments or valid.sum() < 50:
        raise InputError(
            f"{data.name}: too few usable samples ({int(valid.sum())}) after splitting at time gaps "
            f"and trimming segment edges; need at least 50"
        )
    return States(
        t=data.t, u=data.u, q=q, qd=qd, qdd=qdd, eps=eps, valid=valid,
        segments=tuple(segments), windows=tuple(windows), max_delay=max_delay,
    )
