"""The maths every filter shares: continuous prototypes, prewarped Tustin, a vectorised TDF-II.

A filter component holds ``n`` independent SISO filters of one order ``m`` (one per
vector element). Coefficients are arrays of shape ``(n, m + 1)``: continuous ones in
descending powers of ``s`` (the convention of ``scipy.signal.freqs``), discrete ones in
ascending powers of ``z^-1`` with ``a[:, 0] == 1`` (``scipy.signal.lfilter``). The state
of the transposed direct form II is an array of shape ``(n, m)``.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba.extending import register_jitable

TWO_PI = 2.0 * math.pi


class Prototype(NamedTuple):
    """A bank of continuous transfer functions and the frequency [Hz] each is prewarped at."""
    num: np.ndarray
    den: np.ndarray
    prewarp: np.ndarray


class Discrete(NamedTuple):
    """A bank of discrete transfer functions; ``passthrough`` marks elements made H = 1."""
    b: np.ndarray
    a: np.ndarray
    passthrough: np.ndarray


def nyquist(ts: float) -> float:
    """The Nyquist frequency [Hz] of sampling time ``ts`` [s]."""
    return 0.5 / ts


def at_nyquist(f: np.ndarray, ts: float) -> np.ndarray:
    """True where ``f`` [Hz] equals the Nyquist frequency (to rounding: scripts compute it)."""
    fn = nyquist(ts)
    return np.abs(np.asarray(f, dtype=float) - fn) <= 1e-9 * fn


def above_nyquist(f: np.ndarray, ts: float) -> np.ndarray:
    """True where ``f`` [Hz] lies above the Nyquist frequency (not merely at it)."""
    f = np.asarray(f, dtype=float)
    return (f > nyquist(ts)) & ~at_nyquist(f, ts)


def _vectors(*xs: np.ndarray | float) -> list[np.ndarray]:
    """The arguments as 1-D float arrays of one common length (scalars broadcast)."""
    return [np.array(v, dtype=float) for v in np.broadcast_arrays(*(np.atleast_1d(x) for x in xs))]


# -- continuous prototypes (frequencies in Hz, one entry per element) --------------------
def low_pass_1(f: np.ndarray | float) -> Prototype:
    """H = 1/(s/w + 1), prewarped at the pole."""
    (f,) = _vectors(f)
    w = TWO_PI * f
    zero, one = np.zeros_like(w), np.ones_like(w)
    return Prototype(np.stack([zero, one], 1), np.stack([1 / w, one], 1), f)


def low_pass_2(f: np.ndarray | float, d: np.ndarray | float) -> Prototype:
    """H = 1/((s/w)^2 + 2 d s/w + 1), prewarped at the pole."""
    f, d = _vectors(f, d)
    w = TWO_PI * f
    zero, one = np.zeros_like(w), np.ones_like(w)
    return Prototype(np.stack([zero, zero, one], 1), np.stack([1 / w**2, 2 * d / w, one], 1), f)


def lead_lag(fz: np.ndarray | float, fp: np.ndarray | float) -> Prototype:
    """H = (s/wz + 1)/(s/wp + 1), prewarped at sqrt(wz wp), where its phase peaks."""
    fz, fp = _vectors(fz, fp)
    wz, wp = TWO_PI * fz, TWO_PI * fp
    one = np.ones_like(wz)
    return Prototype(np.stack([1 / wz, one], 1), np.stack([1 / wp, one], 1), np.sqrt(fz * fp))


def weak_integrator(fz: np.ndarray | float) -> Prototype:
    """H = (s + wz)/s, prewarped at the zero."""
    (fz,) = _vectors(fz)
    wz = TWO_PI * fz
    zero, one = np.zeros_like(wz), np.ones_like(wz)
    return Prototype(np.stack([one, wz], 1), np.stack([one, zero], 1), fz)


def skewed_notch(fz: np.ndarray | float, dz: np.ndarray | float,
                 fp: np.ndarray | float, dp: np.ndarray | float) -> Prototype:
    """H = ((s/wz)^2 + 2 dz s/wz + 1)/((s/wp)^2 + 2 dp s/wp + 1), prewarped at sqrt(wz wp).

    For the usual notch (wz == wp) that is the notch frequency itself, so the dip stays
    exactly where it was designed.
    """
    fz, dz, fp, dp = _vectors(fz, dz, fp, dp)
    wz, wp = TWO_PI * fz, TWO_PI * fp
    one = np.ones_like(wz)
    return Prototype(np.stack([1 / wz**2, 2 * dz / wz, one], 1),
                     np.stack([1 / wp**2, 2 * dp / wp, one], 1), np.sqrt(fz * fp))


# -- discretisation ----------------------------------------------------------------------
def _basis(m: int) -> np.ndarray:
    """Row p: coefficients in z^-1 of (1 - z^-1)^p (1 + z^-1)^(m - p)."""
    rows = []
    for p in range(m + 1):
        c = np.array([1.0])
        for _ in range(p):
            c = np.convolve(c, [1.0, -1.0])
        for _ in range(m - p):
            c = np.convolve(c, [1.0, 1.0])
        rows.append(c)
    return np.array(rows)


def tustin(proto: Prototype, ts: float) -> Discrete:
    """Discretise with Tustin, prewarped so that H(e^{jwT}) = H(jw) at each element's
    prewarp frequency: s = K (1 - z^-1)/(1 + z^-1) with K = w/tan(w ts/2).

    A prewarp frequency of 0 means no prewarping (K = 2/ts, the trapezoidal rule). An
    element prewarped exactly at Nyquist (K = 0, every s-term vanishes) becomes a
    pass-through H = 1; the caller decides whether to accept that and says so.
    """
    num = np.atleast_2d(np.asarray(proto.num, dtype=float))
    den = np.atleast_2d(np.asarray(proto.den, dtype=float))
    n, m1 = den.shape
    m = m1 - 1
    f = np.broadcast_to(np.asarray(proto.prewarp, dtype=float), (n,))
    through = at_nyquist(f, ts)
    w = TWO_PI * np.where(through | (f == 0), 0.25 / ts, f)  # placeholders, replaced below
    k = np.where(f == 0, 2.0 / ts, w / np.tan(0.5 * w * ts))
    # s^p -> K^p (1 - q)^p (1 + q)^(m - p) after multiplying through by (1 + q)^m
    powers = k[:, None] ** np.arange(m, -1, -1)[None, :]  # column j holds K^(m - j)
    basis = _basis(m)[::-1]  # row j: the basis of s^(m - j)
    b = (num * powers) @ basis
    a = (den * powers) @ basis
    b = b / a[:, :1]
    a = a / a[:, :1]
    unit = np.zeros(m1)
    unit[0] = 1.0
    b[through] = unit
    a[through] = unit
    return Discrete(b, a, through)


def parallel(*parts: Discrete) -> Discrete:
    """The sum of discrete filter banks (their outputs added), over a common denominator."""
    b, a = parts[0].b, parts[0].a
    for p in parts[1:]:
        b = _convolve_rows(b, p.a) + _convolve_rows(p.b, a)
        a = _convolve_rows(a, p.a)
    through = np.logical_or.reduce([p.passthrough for p in parts])
    return Discrete(b, a, through)


def _convolve_rows(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Row-wise polynomial products (rows of equal length in, rows of equal length out)."""
    return np.array([np.convolve(u, v) for u, v in zip(x, y)])


def pid(kp: np.ndarray | float, ki: np.ndarray | float, kd: np.ndarray | float,
        fd: np.ndarray | float, ts: float) -> Discrete:
    """A discrete PID bank, H = kp + ki/s + kd s/(s/wd + 1), each term where it matters.

    The integral is the trapezoidal rule (Tustin without prewarp: a constant error e
    ramps the output at exactly ki e per second); the filtered derivative is Tustin
    prewarped at its pole wd. One prewarp for all three would scale the integral gain
    by tan(wd ts/2)/(wd ts/2), 27 % at a quarter of the sampling rate.
    """
    kp, ki, kd, fd = _vectors(kp, ki, kd, fd)
    zero, one = np.zeros_like(fd), np.ones_like(fd)
    wd = TWO_PI * fd
    integral = tustin(Prototype(np.stack([zero, ki], 1), np.stack([one, zero], 1), zero), ts)
    derivative = tustin(Prototype(np.stack([kd, zero], 1), np.stack([1 / wd, one], 1), fd), ts)
    proportional = Discrete(kp[:, None], one[:, None], np.zeros(len(fd), dtype=bool))
    return parallel(proportional, integral, derivative)


# -- time response -----------------------------------------------------------------------
@register_jitable(inline="always")
def tdf2_element(p: np.ndarray, b: int, a: int, z: np.ndarray, at: int, m: int, x: float) -> float:
    """One sample of one TDF-II filter of order ``m`` in a compiled step: its coefficients
    ``p[b:b+m+1]`` and ``p[a:a+m+1]``, its state ``z[at:at+m]`` (updated). The operations
    of ``tdf2_step`` in its order (``b1 x - a1 y + z1``), so its bits; a plain function
    where no step is compiled."""
    y = p[b] * x + (z[at] if m else 0.0)
    for j in range(m - 1):          # z[j + 1] is read before it is overwritten
        z[at + j] = p[b + j + 1] * x - p[a + j + 1] * y + z[at + j + 1]
    if m:
        z[at + m - 1] = p[b + m] * x - p[a + m] * y
    return y


def tdf2_step(b: np.ndarray, a: np.ndarray, z: np.ndarray, x: np.ndarray,
              active: np.ndarray | None = None) -> np.ndarray:
    """One sample of ``n`` transposed-direct-form-II filters; update the state ``z`` in place.

    ``b``, ``a``: shape (n, m + 1), ``a[:, 0] == 1``; ``z``: shape (n, m); ``x``: shape (n,).
    Elements where ``active`` is False keep their state and output NaN (the state must
    never take in a bad sample: it would poison every later output).
    """
    x = np.asarray(x, dtype=float)
    y = b[:, 0] * x + (z[:, 0] if z.shape[1] else 0.0)
    m = z.shape[1]
    new = np.empty_like(z)
    for i in range(m - 1):
        new[:, i] = b[:, i + 1] * x - a[:, i + 1] * y + z[:, i + 1]
    if m:
        new[:, m - 1] = b[:, m] * x - a[:, m] * y
    if active is None:
        z[...] = new
        return y
    z[active] = new[active]
    return np.where(active, y, np.nan)
