"""Robust states (position, velocity, acceleration) from a noisy, quantised axis log.

Each segment is either band-limited and decimated (conditioning.py: the same
zero-phase low-pass on position and effort, the IDIM-LS practice), or, when its
signal band reaches close to the log's Nyquist rate, differentiated at its own
rate by a Savitzky-Golay filter as below.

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

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import signal

from analysis.errors import InputError
from validate.conditioning import (BAND_MARGIN, TRANSIENT_PERIODS, Conditioning, band_limited,
                                   choose_cutoff, noise_gain, plan, zero_phase)
from validate.conditioning import resolution as encoder_resolution
from validate.comparison import low_pass as comparison_low_pass, variance_share
from validate.comparison import smooth as comparison_smooth
from validate.data import AxisData

POLYORDER = 3
MIN_SEGMENT = 21          # samples; shorter runs cannot be differentiated robustly
GAP_FACTOR = 2.5          # a time step this much longer than its neighbours starts a segment
MAX_DELAY_S = 0.25        # the time_delay search range is +- min(MAX_DELAY_S, MAX_DELAY_SAMPLES*dt)
MAX_DELAY_SAMPLES = 25
MIN_DELAY_RANGE = 0.1     # [s] and at least this on a band-limited log (its samples are short)
DEADBAND_SIGMAS = 3.0     # |velocity| below this many noise sigmas counts as standstill
RIPPLE_BAND_FACTOR = 1.2  # an effort band this much beyond the motion's is looked at
PERIODIC_SHARE = 0.1      # and taken when this share of it repeats over position
REVERSAL_BUDGET = 0.4     # the share of a log the reversals' neighbourhoods may take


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
    #: the velocity of the direction-dependent terms and of the masks, when not ``qd``: on a
    #: band-limited log the less filtered one (conditioning.band_limited); ``q`` is likewise
    qd_nl: np.ndarray | None = None
    #: how each segment was conditioned, and which raw samples it came from
    conditioning: tuple[Conditioning, ...] = ()
    raw_segments: tuple[slice, ...] = ()
    #: [s] samples this close to a reversal, start or stop are not used (default max_delay)
    reversal_span: float | None = None
    #: the noise level of the significance tests when fixed for the whole diagnosis (on a
    #: band-limited log: from the residual of the richest model, selection.full_model_noise);
    #: None: estimated from each residual tested (second differences)
    test_noise: float | None = None
    #: per segment, the cut-off [Hz] at which effort and columns are low-passed once more
    #: within the usable stretches (comparison.py), or None; empty: none anywhere
    comparison: tuple[float | None, ...] = ()
    #: interpolants of the state series, built once (basis.shifted); not part of the value
    splines: dict = field(default_factory=dict, compare=False, repr=False)

    def smooth(self, x: np.ndarray) -> np.ndarray:
        """``x`` (one value per sample) through each segment's own low-pass: what a column
        computed from the states needs to compare with the filtered effort."""
        if not any(c.filtered for c in self.conditioning):
            return x
        out = np.array(x, dtype=float, copy=True)
        for seg, cond in zip(self.segments, self.conditioning):
            out[seg] = cond.smooth(out[seg])
        return out

    def compared(self, x: np.ndarray) -> np.ndarray:
        """``x`` (one value per sample, already through the effort's low-pass) through the
        comparison band's second one (identity where there is none)."""
        if not any(c is not None for c in self.comparison):
            return x
        memo = self.splines.get("comparison")
        if memo is None or memo[0] is not self.comparison:
            usable = self.usable
            weights = [usable[seg].astype(float) for seg in self.segments]
            norms = [None if cut is None else comparison_smooth(w, c, cut)
                     for w, c, cut in zip(weights, self.conditioning, self.comparison)]
            memo = (self.comparison, weights, norms)
            self.splines["comparison"] = memo
        out = np.array(x, dtype=float, copy=True)
        for seg, cond, cut, weight, norm in zip(self.segments, self.conditioning, self.comparison,
                                                memo[1], memo[2]):
            if cut is not None:
                out[seg] = comparison_low_pass(out[seg], weight, cond, cut, norm)
        return out

    @property
    def inflation(self) -> float:
        """Low-frequency over per-sample noise power of the (filtered) effort, sample-weighted."""
        if not self.conditioning:
            return 1.0
        sizes = [seg.stop - seg.start for seg in self.segments]
        cuts = self.comparison or (None,) * len(self.conditioning)
        # the second low-pass keeps the low-frequency power and lowers the per-sample variance
        values = [c.inflation / (variance_share(c, cut) if cut is not None else 1.0)
                  for c, cut in zip(self.conditioning, cuts)]
        return float(np.average(values, weights=sizes))

    @property
    def has_position(self) -> bool:
        """Tell whether an absolute position is known (needed by position-dependent terms)."""
        return self.q is not None

    @property
    def direction_velocity(self) -> np.ndarray:
        """The velocity whose sign the direction-dependent terms and the masks use."""
        return self.qd if self.qd_nl is None else self.qd_nl

    @property
    def moving(self) -> np.ndarray:
        """Samples outside the velocity deadband."""
        return np.abs(self.direction_velocity) > self.eps

    @property
    def usable(self) -> np.ndarray:
        """Samples that fits and validations use.

        Valid (away from segment edges), moving (friction at standstill is
        anywhere within the stiction band and the sign of a velocity within the
        deadband is noise) and away from reversals (see away_from_reversals).
        """
        span = self.max_delay if self.reversal_span is None else self.reversal_span
        return self.valid & self.moving & away_from_reversals(
            self.t, self.direction_velocity, self.eps, self.segments, span)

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


def cutoff_of(data: AxisData) -> float:
    """The signal band of the log [Hz]: the broadest of its segments' (conditioning.py)."""
    best = 0.0
    for seg in split_segments(data.t):
        if seg.stop - seg.start < MIN_SEGMENT:
            continue
        dt = float(np.median(np.diff(data.t[seg])))
        best = max(best, _segment_band(data, seg, dt)[0])
    return best


def _segment_band(data: AxisData, seg: slice, dt: float, inertia: float = 0.0,
                  viscous: float = 0.0) -> tuple[float, float, bool]:
    """The band of one segment: the motion's (position or velocity), widened where what
    lies beyond the motion's band repeats over position (a ripple at speed), to the
    effort's own band and to the ripple's at the top speed. A loop's reaction to encoder
    counts also reaches further, but is not periodic in position, and letting it in would
    let in the counts' acceleration noise too. Above the loop's bandwidth a ripple moves
    the axis more than the command: what repeats is looked for in the effort less what
    the nominal ``inertia`` and ``viscous`` make of the band's motion. Returns the cut-off,
    the top of the motion's own band, and whether a ripple widened it."""
    if data.qd is None:
        x = data.q[seg]
        motion = choose_cutoff(x, dt, encoder_resolution(x), 1)
    else:
        motion = choose_cutoff(data.qd[seg], dt, 0.0, 0)
    top = motion / BAND_MARGIN
    motion = max(motion, _reversal_band(data, seg, dt, motion))
    if data.q is None:
        return motion, top, False
    effort = choose_cutoff(data.u[seg], dt, 0.0, 0)
    fs = 1.0 / dt
    # the effort's band, or else octaves above the motion's: a point-to-point move sweeps
    # a ripple's frequency over the band its speeds make, and a loop's reaction to the
    # counts may then hide it in the effort's spectrum
    tops = [effort] if RIPPLE_BAND_FACTOR * motion < effort < 0.4 * fs else \
        [motion * 2.0 ** k for k in range(1, 8) if motion * 2.0 ** k <= 0.4 * fs]
    q = data.q[seg]
    for hi in tops:
        band = signal.butter(4, [motion, hi], btype="bandpass", fs=fs, output="sos")
        beyond = signal.sosfiltfilt(band, data.u[seg])
        if inertia or viscous:
            qd = np.gradient(signal.sosfiltfilt(band, q), dt)
            beyond = beyond - inertia * np.gradient(qd, dt) - viscous * qd
        share, period = periodic_fit(q, beyond)
        if share > PERIODIC_SHARE and period > 0.0:
            reach = max(hi if hi == effort else motion, _ripple_top(data, seg, dt, motion, period))
            return reach, top, True
    return motion, top, False


def _ripple_top(data: AxisData, seg: slice, dt: float, motion: float, period: float) -> float:
    """RIPPLE_BAND_FACTOR times the frequency of a ripple of ``period`` at the top speed
    (within 0.4 of the rate): its whole band."""
    fs = 1.0 / dt
    smooth = signal.sosfiltfilt(signal.bessel(2, motion, fs=fs, output="sos", norm="mag"),
                                np.gradient(data.q[seg], dt))
    speed = float(np.quantile(np.abs(smooth), 0.99))
    return float(min(0.4 * fs, RIPPLE_BAND_FACTOR * speed / period))


def _reversal_band(data: AxisData, seg: slice, dt: float, band: float) -> float:
    """The cut-off below which the samples near reversals, starts and stops (kept clear of
    by the filter's settling time, conditioning.transient) would take more than
    REVERSAL_BUDGET of the log: a slow filter on a motion that often reverses leaves nothing."""
    x = data.qd[seg] if data.qd is not None else np.gradient(data.q[seg], dt)
    smooth = signal.sosfiltfilt(signal.bessel(2, min(band, 0.2 / dt), fs=1.0 / dt, output="sos",
                                              norm="mag"), x)
    level = 0.02 * float(np.max(np.abs(smooth))) if smooth.size else 0.0
    state = np.sign(smooth) * (np.abs(smooth) > level)
    moving = state[state != 0]
    changes = int(np.sum(moving[1:] != moving[:-1]))          # reversals
    still = np.concatenate([[0], (state == 0).astype(int), [0]])
    starts, ends = np.nonzero(np.diff(still) == 1)[0], np.nonzero(np.diff(still) == -1)[0]
    changes += int(np.sum((ends - starts) * dt > 0.1))         # stops that last
    duration = float(data.t[seg][-1] - data.t[seg][0])
    if duration <= 0.0 or changes == 0:
        return 0.0
    # each change costs 2 * TRANSIENT_PERIODS / cutoff seconds
    return 2.0 * TRANSIENT_PERIODS * changes / (REVERSAL_BUDGET * duration)


def periodic_fit(q: np.ndarray, x: np.ndarray) -> tuple[float, float]:
    """The largest share of ``x``'s power that one sinusoid over position explains, at the
    periods the spatial spectrum suggests (ripple.period_brackets): near 0 for a signal that
    does not repeat over position; and the period [unit of q] that gives it (0 when none
    is tried)."""
    from validate.ripple import period_brackets
    total = float(x @ x)
    best, best_period = 0.0, 0.0
    for lo, hi in period_brackets(q, x, peaks=3):
        for period in np.linspace(lo, hi, 15):
            angle = 2.0 * np.pi * q / period
            basis = np.column_stack([np.sin(angle), np.cos(angle)])
            coef = np.linalg.lstsq(basis, x, rcond=None)[0]
            rest = x - basis @ coef
            share = 1.0 - float(rest @ rest) / total if total > 0 else 0.0
            if share > best:
                best, best_period = share, float(period)
    return best, best_period


def estimate_states(data: AxisData, cutoff: float | None = None, inertia: float = 0.0,
                    viscous: float = 0.0) -> States:
    """Condition each segment of the log and mark the samples usable for fitting.

    ``cutoff`` [Hz] fixes the band of every segment (logs whose axes must share one time
    base, as the torso's two drives); by default each segment's own is chosen
    (conditioning.choose_cutoff), raised so that the reversals take at most
    REVERSAL_BUDGET of the log, and for a ripple at speed (the nominal ``inertia`` and
    ``viscous`` help see it: _segment_band)."""
    pieces: dict[str, list[np.ndarray]] = {k: [] for k in ("t", "u", "q", "qd", "qdd", "qd_nl", "eps",
                                                           "valid")}
    segments, raw_segments, windows, conds = [], [], [], []
    steps = np.diff(data.t)
    dt_all = float(np.median(steps))
    max_delay = min(MAX_DELAY_S, MAX_DELAY_SAMPLES * dt_all)
    span = 0.0
    filtered_any = False
    plans = []
    for seg in split_segments(data.t):
        length = seg.stop - seg.start
        if length < MIN_SEGMENT:
            continue
        dt = float(np.median(np.diff(data.t[seg])))
        band, top, ripple = (cutoff, None, False) if cutoff is not None else \
            _segment_band(data, seg, dt, inertia, viscous)
        cond = replace(plan(1.0 / dt, band, length, top, velocity=data.qd is not None), ripple=ripple)
        if cond.filtered and data.qd is None:
            cond = replace(cond, quantum=encoder_resolution(data.q[seg]))
        plans.append((seg, dt, cond))
        filtered_any |= plans[-1][2].filtered
    if filtered_any:
        max_delay = min(MAX_DELAY_S, max(max_delay, MIN_DELAY_RANGE))
    start = 0
    for seg, dt, cond in plans:
        length = seg.stop - seg.start
        if cond.filtered:
            out, w = _band_limited(data, seg, dt, cond)
            span = max(span, max(cond.transient(), 3 * dt * cond.step))
        else:
            out, w = _savgol(data, seg, dt)
            span = max(span, max_delay)
        n = out["t"].size
        margin = max(w // 2 if not cond.filtered else 0,
                     int(np.ceil((max_delay + cond.edge()) / (dt * cond.step))) + 1)
        valid = np.zeros(n, dtype=bool)
        if n > 2 * margin:
            valid[margin: n - margin] = True
        out["valid"] = valid
        if out.get("qd_nl") is None:
            out["qd_nl"] = out["qd"]
        for key in pieces:
            pieces[key].append(out[key] if out.get(key) is not None else np.zeros(n))
        segments.append(slice(start, start + n))
        raw_segments.append(seg)
        windows.append(w)
        conds.append(cond)
        start += n
    valid = np.concatenate(pieces["valid"]) if segments else np.zeros(0, dtype=bool)
    if not segments or valid.sum() < 50:
        raise InputError(
            f"{data.name}: too few usable samples ({int(valid.sum())}) after splitting at time gaps "
            f"and trimming segment edges; need at least 50"
        )
    cat = {k: np.concatenate(v) for k, v in pieces.items()}
    return States(
        t=cat["t"], u=cat["u"], q=cat["q"] if data.q is not None else None, qd=cat["qd"],
        qdd=cat["qdd"], eps=cat["eps"], valid=valid, segments=tuple(segments),
        qd_nl=cat["qd_nl"] if filtered_any else None,
        windows=tuple(windows), max_delay=max_delay, conditioning=tuple(conds),
        raw_segments=tuple(raw_segments), reversal_span=span if filtered_any else None,
    )


def _band_limited(data: AxisData, seg: slice, dt: float, cond: Conditioning
                  ) -> tuple[dict[str, np.ndarray | None], int]:
    velocity = data.qd is not None
    raw = data.qd[seg] if velocity else data.q[seg]
    out: dict[str, np.ndarray | None] = band_limited(raw, data.u[seg], dt, cond,
                                                     "qd" if velocity else "q")
    keep = out.pop("keep")
    out["t"] = data.t[seg][keep]
    fine = cond.fine_pass()
    residue = float(np.std(raw - zero_phase(fine, raw, cond.rate / cond.accurate)))
    if velocity:
        if data.q is not None:
            out["q"] = data.q[seg][keep]
        sigma_raw, gain = residue, noise_gain(cond, dt, 0)
    else:
        sigma_raw = max(residue, encoder_resolution(raw) / math.sqrt(12.0))
        gain = noise_gain(cond, dt, 1)
    out["eps"] = np.full(keep.size, DEADBAND_SIGMAS * sigma_raw * gain)
    return out, 0


def _savgol(data: AxisData, seg: slice, dt: float) -> tuple[dict[str, np.ndarray | None], int]:
    length = seg.stop - seg.start
    out: dict[str, np.ndarray | None] = {"t": data.t[seg], "u": data.u[seg]}
    if data.qd is not None:
        w = min(choose_window(data.qd[seg], dt, 1), length - (1 - length % 2))
        raw = data.qd[seg]
        out["qd"] = _smooth(raw, w, 0, dt)
        out["qdd"] = _smooth(raw, w, 1, dt)
        gain = np.linalg.norm(signal.savgol_coeffs(w, POLYORDER, deriv=0))
        sigma_raw = float(np.std(raw - out["qd"]))
        if data.q is not None:
            out["q"] = _smooth(data.q[seg], w, 0, dt)
    else:
        raw = data.q[seg]
        w = min(choose_window(raw, dt, 2), length - (1 - length % 2))
        out["q"] = _smooth(raw, w, 0, dt)
        out["qd"] = _smooth(raw, w, 1, dt)
        out["qdd"] = _smooth(raw, w, 2, dt)
        gain = np.linalg.norm(signal.savgol_coeffs(w, POLYORDER, deriv=1, delta=dt))
        sigma_raw = float(np.std(raw - out["q"]))
    out["eps"] = np.full(length, DEADBAND_SIGMAS * sigma_raw * gain)
    return out, w
