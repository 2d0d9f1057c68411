"""Band-limited states from quantised positions: the same zero-phase low-pass on position and
effort, a cut-off chosen from the data, then decimation (the IDIM-LS practice).

Why: a closed loop turns every encoder count into effort. The logged effort then
holds fast motion the encoder cannot see (a fraction of a count), and the
acceleration of a quantised position is mostly noise above the trajectory's band.
Differentiating harder does not help; comparing effort and model only in the band
where the position is known does. Both sides go through the same filter, so the
comparison stays exact for every linear term (the filtered effort of J qdd is J
times the acceleration of the filtered position) and nearly so for the others
(their columns get the same filter again at the decimated rate, basis.py). No
bias from the filter, then, and none from its phase: it runs forwards and
backwards.

The cut-off is where the position spectrum falls to SIGNAL_TO_FLOOR times its
noise floor (the larger of the quantisation floor, res^2/(6 fs), and the median
of the spectrum's upper half): the trajectory's band, not more. Effort noise in
the band then scales with the cut-off, not the sample rate. After the filter the
samples are decimated to OVERSAMPLE times the cut-off.

When the band reaches close to the log's own Nyquist rate (slow logs: the
thesis's 50 Hz torso logs, the screw drives' 78 Hz), there is nothing to
decimate and the states come from a cubic Savitzky-Golay filter instead
(derivatives.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import fft, signal

ORDER = 6                 # Bessel order of each pass (zero phase: twice)
OVERSAMPLE = 10           # decimated rate over the cut-off
SIGNAL_TO_FLOOR = 100.0   # spectrum bins this far above the noise floor are the motion's
VELOCITY_SHARE = 0.9999   # the band holds this share of the motion's velocity power
BAND_MARGIN = 1.5         # the cut-off is this many times the band's top
MIN_SAMPLES = 1500        # decimate no further than to this many samples per segment
TRANSIENT_PERIODS = 0.8   # reversals are kept clear of by this many periods of the cut-off
MIN_RATIO = 12.0          # a log whose rate is less than this times the band is not filtered
MIN_RATIO_VELOCITY = 20.0  # (a logged velocity: nor below this; it is not quantised)
ACCURATE = 4.0            # the nonlinear columns' states are filtered at this times the cut-off


@dataclass(frozen=True)
class Conditioning:
    """How one segment was conditioned (cutoff None: Savitzky-Golay, not decimated)."""

    rate: float                       # raw sample rate [Hz]
    cutoff: float | None = None       # [Hz]
    step: int = 1                     # decimation factor
    offset: int = 0                   # first raw sample kept
    accurate: float | None = None     # [Hz] cut-off of the states of the nonlinear columns
    motion_top: float | None = None   # [Hz] top of the motion's band (the cut-off's reason)
    quantum: float = 0.0              # [rad] the encoder's step (0: no quantised position)
    #: E[second difference^2] / sigma^2 and the per-sample variance / sigma^2 of white raw
    #: noise of variance sigma^2 after the filter and decimation (1 and 6 without a filter)
    d2_gain: float = 6.0
    variance_gain: float = 1.0
    #: the band was widened for a ripple at speed: no comparison band below it
    #: (comparison.py), which would filter the ripple away with the counts' noise
    ripple: bool = False

    @property
    def filtered(self) -> bool:
        """Whether the segment was low-passed and decimated."""
        return self.cutoff is not None

    @property
    def inflation(self) -> float:
        """Low-frequency noise power over per-sample variance: how much a slowly varying
        column's fit sees of filtered noise, relative to white noise of the same variance."""
        return (1.0 / self.step) / self.variance_gain if self.filtered else 1.0

    def low_pass(self, rate: float | None = None) -> np.ndarray:
        """The Bessel low-pass (second-order sections, -3 dB at the cut-off) at ``rate``
        (default: the raw rate). Bessel, not Butterworth: its step response hardly
        overshoots and settles within half a period of the cut-off (a Butterworth rings
        for two), so a friction step or a stick leaves only its neighbourhood unusable."""
        fs = self.rate if rate is None else rate
        return signal.bessel(ORDER, self.cutoff, fs=fs, output="sos", norm="mag")

    def fine_pass(self) -> np.ndarray:
        """The low-pass of the nonlinear columns' states (at the raw rate): a Butterworth at
        ACCURATE times the cut-off, flat to a part in 1e9 in the band, and below the
        decimated Nyquist rate (OVERSAMPLE / 2 times the cut-off), so nothing aliases."""
        return signal.butter(ORDER, self.accurate, fs=self.rate, output="sos")

    def smooth(self, x: np.ndarray) -> np.ndarray:
        """The effort's own low-pass applied at the decimated rate (identity when not filtered).

        In the frequency domain, with the raw-rate filter's exact magnitude: a filter
        designed again at the decimated rate would differ from it by a few per cent near
        the cut-off (the bilinear transform's warping), and a gravity effort there would
        then not match its filtered self."""
        if not self.filtered or x.size < 8:
            return x
        n = x.size
        pad = int(min(n - 1, math.ceil(3.0 * self.rate / self.step / self.cutoff)))
        padded = np.concatenate([2.0 * x[0] - x[pad:0:-1], x, 2.0 * x[-1] - x[-2:-pad - 2:-1]])
        size = fft.next_fast_len(padded.size, real=True)
        gain = _power_response(self.rate, self.cutoff, self.step, size)
        return fft.irfft(fft.rfft(padded, size) * gain, size)[pad:pad + n]

    def transient(self) -> float:
        """[s] how long after a step the filtered step is within 0.1 % of it: reversals
        are kept this far clear."""
        return TRANSIENT_PERIODS / self.cutoff if self.filtered else 0.0

    def edge(self) -> float:
        """[s] how far from a segment's ends the filtered signals are trusted (the start-up
        of the forward and backward passes, beyond the padding)."""
        return 1.5 / self.cutoff if self.filtered else 0.0


@lru_cache(maxsize=64)
def _power_response(rate: float, cutoff: float, step: int, size: int) -> np.ndarray:
    """|H|^2 of the raw-rate low-pass at the frequencies of a ``size``-point FFT at rate/step."""
    sos = signal.bessel(ORDER, cutoff, fs=rate, output="sos", norm="mag")
    f = fft.rfftfreq(size, step / rate)
    _, h = signal.sosfreqz(sos, worN=f, fs=rate)
    return np.abs(h) ** 2


def zero_phase(sos: np.ndarray, x: np.ndarray, samples_per_period: float) -> np.ndarray:
    """Forwards and backwards, padded by reflection over three periods of the cut-off
    (scipy's default padding is a few samples: the passes' start-up would reach far in)."""
    pad = int(min(x.size - 1, math.ceil(3.0 * samples_per_period)))
    return signal.sosfiltfilt(sos, x, padtype="odd", padlen=pad)


def resolution(q: np.ndarray) -> float:
    """The encoder step of a quantised position: its smallest nonzero change."""
    steps = np.abs(np.diff(q))
    steps = steps[steps > 1e-12 * max(1.0, float(np.max(np.abs(q))))]
    return float(np.min(steps)) if steps.size else 0.0


def choose_cutoff(x: np.ndarray, dt: float, quantum: float = 0.0, derivative: int = 1) -> float:
    """The cut-off for a segment [Hz]: BAND_MARGIN times the frequency below which
    VELOCITY_SHARE of the motion's velocity power lies (``x`` a position, ``derivative``
    1; or a velocity, ``derivative`` 0).

    The spectrum counts only where it stands SIGNAL_TO_FLOOR above its noise floor (the
    larger of the quantisation floor ``quantum^2 / (6 fs)`` and the median of its upper
    half), so quantisation and its tones do not widen the band."""
    fs = 1.0 / dt
    nper = int(min(x.size, 2 ** math.ceil(math.log2(max(8.0, 4.0 * fs)))))
    f, psd = signal.welch(signal.detrend(x), fs=fs, nperseg=nper)
    floor = max(float(np.median(psd[psd.size // 2:])), quantum**2 / (6.0 * fs))
    power = np.where(psd > SIGNAL_TO_FLOOR * floor, psd, 0.0) * f ** (2 * derivative)
    power[0] = 0.0
    total = float(power.sum())
    if total <= 0.0:
        return fs / 2.0
    share = np.cumsum(power) / total
    top = float(f[min(int(np.searchsorted(share, VELOCITY_SHARE)), f.size - 1)])
    return max(BAND_MARGIN * top, 4.0 * float(f[1]))


def _impulse(sos: np.ndarray, length: int) -> np.ndarray:
    delta = np.zeros(length)
    delta[length // 2] = 1.0
    return signal.sosfiltfilt(sos, delta)


def plan(rate: float, cutoff: float, samples: int, motion_top: float | None = None,
         velocity: bool = False) -> Conditioning:
    """The conditioning of a segment of ``samples`` at ``rate`` with band ``cutoff``;
    unfiltered when the rate is less than MIN_RATIO times the band (MIN_RATIO_VELOCITY for a
    logged ``velocity``). ``motion_top`` is where the motion's band ends (default
    cutoff / BAND_MARGIN)."""
    top = cutoff / BAND_MARGIN if motion_top is None else min(motion_top, cutoff / BAND_MARGIN)
    if rate < (MIN_RATIO_VELOCITY if velocity else MIN_RATIO) * cutoff:
        return Conditioning(rate=rate)
    step = max(1, int(min(rate // (OVERSAMPLE * cutoff), samples // MIN_SAMPLES)))
    accurate = min(ACCURATE * cutoff, rate / 4.0, 0.45 * rate / step)
    base = Conditioning(rate=rate, cutoff=cutoff, step=step, accurate=accurate, motion_top=top)
    length = int(min(2 ** 16, max(64, 40 * rate / cutoff)))
    h = _impulse(base.low_pass(), length)
    # autocorrelation of filtered white noise at lags 0, step, 2 step
    r = [float(h[: h.size - k] @ h[k:]) for k in (0, step, 2 * step)]
    return Conditioning(rate=rate, cutoff=cutoff, step=step, accurate=accurate, motion_top=top,
                        d2_gain=6.0 * r[0] - 8.0 * r[1] + 2.0 * r[2], variance_gain=r[0])


def band_limited(x: np.ndarray, u: np.ndarray, dt: float, cond: Conditioning, deriv_of: str
                 ) -> dict[str, np.ndarray]:
    """Filter ``x`` (position, or velocity when ``deriv_of == 'qd'``) and the effort ``u`` alike,
    differentiate and decimate. Also returns the states the nonlinear columns are made of
    (``q``, ``qd_nl``: through fine_pass), so that inside the band they are not attenuated
    (cos of an attenuated position is not the filtered cos)."""
    sos = cond.low_pass()
    period = cond.rate / cond.cutoff
    keep = np.arange(cond.offset, x.size, cond.step)
    xf = zero_phase(sos, x, period)
    out = {"keep": keep, "u": zero_phase(sos, u, period)[keep]}
    d1 = derivative(xf, dt)
    fine = cond.fine_pass()
    x_nl = zero_phase(fine, x, cond.rate / cond.accurate)
    if deriv_of == "q":
        out.update(q=x_nl[keep], qd=d1[keep], qdd=derivative(d1, dt)[keep],
                   qd_nl=derivative(x_nl, dt)[keep])
    else:
        out.update(qd=xf[keep], qdd=d1[keep], qd_nl=x_nl[keep])
    return out


def derivative(x: np.ndarray, dt: float) -> np.ndarray:
    """Fourth-order central differences (error (w dt)^4 / 30: a two-point difference's
    (w dt)^2 / 6 is 1 % at a twentieth of the rate, which an inertia error makes up for)."""
    if x.size < 5:
        return np.gradient(x, dt)
    out = np.empty_like(x, dtype=float)
    out[2:-2] = (x[:-4] - 8.0 * x[1:-3] + 8.0 * x[3:-1] - x[4:]) / (12.0 * dt)
    edge = np.gradient(x[:3], dt), np.gradient(x[-3:], dt)
    out[:2], out[-2:] = edge[0][:2], edge[1][1:]
    return out


def noise_gain(cond: Conditioning, dt: float, order: int) -> float:
    """Std of the ``order``-th derivative of the nonlinear columns' states (fine_pass) per
    unit white noise: what the velocity deadband is made of."""
    length = int(min(2 ** 16, max(64, 40 * cond.rate / cond.accurate)))
    h = _impulse(cond.fine_pass(), length)
    for _ in range(order):
        h = np.gradient(h, dt)
    return float(np.linalg.norm(h))


def condition_like(cond: Conditioning, x: np.ndarray) -> np.ndarray:
    """``x`` (raw samples of one segment) through the same filter and decimation."""
    if not cond.filtered:
        return x
    return zero_phase(cond.low_pass(), x, cond.rate / cond.cutoff)[cond.offset::cond.step]


def conditioned_like(states, x: np.ndarray) -> np.ndarray:
    """Raw samples ``x`` of a log (one per row) conditioned as ``states`` (derivatives.States)
    conditioned its effort: e.g. the effort noise of a simulated log, to compare with."""
    out = np.concatenate([condition_like(c, x[raw]) for c, raw in
                          zip(states.conditioning, states.raw_segments)])
    return states.compared(out)


def white_level(cond: Conditioning, residual: np.ndarray, usable: np.ndarray) -> tuple[float, int]:
    """The raw white-noise variance behind a band-limited segment's residual, and how many
    samples it rests on.

    Inside the band, noise and an unmodelled effect share every frequency, so second
    differences no longer tell them apart. Above the motion's band and up to a little
    beyond the cut-off the residual is noise (an effect lives where the motion does): its
    Welch spectrum there, divided by the filter's known power response, is the raw level.
    Noise that rises with frequency (a count's acceleration) makes it high: cautious."""
    fs = cond.rate / cond.step
    x = np.where(usable, residual, 0.0)
    share = float(np.mean(usable))
    lo = 1.3 * cond.motion_top
    hi = min(1.5 * cond.cutoff, 0.45 * fs)
    if share <= 0.0 or hi <= lo:
        return 0.0, 0
    nper = int(min(x.size, 2 ** math.ceil(math.log2(max(16.0, 8.0 * fs / cond.motion_top)))))
    f, psd = signal.welch(x - x[usable].mean(), fs=fs, nperseg=nper)
    band = (f >= lo) & (f <= hi)
    if not band.any():
        return 0.0, 0
    _, h = signal.sosfreqz(cond.low_pass(), worN=f[band], fs=cond.rate)
    per_raw = 2.0 / cond.rate * np.abs(h) ** 4       # zero phase: |H|^2 in amplitude
    return float(np.mean(psd[band] / per_raw) / share), int(usable.sum())
