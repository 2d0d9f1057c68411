"""Reference trajectories of the generator family: multisines and point-to-point moves.

Every shape is analytic (position, velocity and acceleration exact at any
instant) and moves the axis through both directions:

- ``multisine``: two to four sines between 0.08 Hz and a top frequency;
- ``trapezoid``: moves between random targets with a trapezoidal velocity
  profile, with dwells (standstill) between them;
- ``scurve``: the same moves with a jerk-limited (7th-order polynomial) profile;
- ``sweep``: back and forth over the range at constant speed with short
  reversals and no dwell (as the thesis's slow torso sweep);
- ``chirp``: a sine whose frequency rises linearly, its amplitude falling so
  that the acceleration stays bounded.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from validate.closed_loop import Reference

Profile = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


def multisine(t: np.ndarray, rng: np.random.Generator, centre: float, span: float,
              top: float) -> Reference:
    """A sum of 2-4 sines with log-uniform frequencies in [0.08, top] Hz, amplitudes ~ 1/f."""
    count = int(rng.integers(2, 5))
    freqs = np.exp(rng.uniform(math.log(0.08), math.log(top), count))
    freqs[0] = min(freqs[0], 0.3)               # one slow sine takes the axis over the range
    amps = 1.0 / freqs
    amps *= span / amps.sum()
    phases = rng.uniform(0.0, 2.0 * math.pi, count)
    q, qd, qdd = np.full_like(t, centre), np.zeros_like(t), np.zeros_like(t)
    for a, f, p in zip(amps, freqs, phases):
        w = 2.0 * math.pi * f
        q += a * np.sin(w * t + p)
        qd += a * w * np.cos(w * t + p)
        qdd -= a * w * w * np.sin(w * t + p)
    return Reference(t, q, qd, qdd)


def chirp(t: np.ndarray, rng: np.random.Generator, centre: float, span: float,
          top: float) -> Reference:
    """A sine from 0.1 Hz up to ``top`` Hz, its amplitude falling as 1/f (bounded velocity)."""
    f0, f1 = 0.1, top
    duration = float(t[-1] - t[0]) or 1.0
    rate = (f1 - f0) / duration
    phase0 = rng.uniform(0.0, 2.0 * math.pi)
    tau = t - t[0]
    f = f0 + rate * tau
    phi = 2.0 * math.pi * (f0 * tau + 0.5 * rate * tau**2) + phase0
    a = span * f0 / f
    a_d = -span * f0 * rate / f**2
    a_dd = 2.0 * span * f0 * rate**2 / f**3
    w = 2.0 * math.pi * f
    w_d = 2.0 * math.pi * rate
    s, c = np.sin(phi), np.cos(phi)
    q = centre + a * s
    qd = a_d * s + a * w * c
    qdd = a_dd * s + 2.0 * a_d * w * c + a * (w_d * c - w * w * s)
    return Reference(t, q, qd, qdd)


def _trapezoid_profile(beta: float) -> Profile:
    """Normalised move s(tau), tau in [0, 1], accelerating over a fraction ``beta`` of it."""
    peak = 1.0 / (1.0 - beta)

    def profile(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        acc = peak / beta
        s = np.where(tau < beta, 0.5 * acc * tau**2,
                     np.where(tau <= 1.0 - beta, 0.5 * peak * beta + peak * (tau - beta),
                              1.0 - 0.5 * acc * (1.0 - tau) ** 2))
        v = np.where(tau < beta, acc * tau, np.where(tau <= 1.0 - beta, peak, acc * (1.0 - tau)))
        a = np.where(tau < beta, acc, np.where(tau <= 1.0 - beta, 0.0, -acc))
        return s, v, a
    profile.peak = peak  # type: ignore[attr-defined]
    return profile


def _scurve_profile() -> Profile:
    """Normalised jerk-limited move: s = 35 tau^4 - 84 tau^5 + 70 tau^6 - 20 tau^7."""
    def profile(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = tau**4 * (35.0 - 84.0 * tau + 70.0 * tau**2 - 20.0 * tau**3)
        v = tau**3 * (140.0 - 420.0 * tau + 420.0 * tau**2 - 140.0 * tau**3)
        a = tau**2 * (420.0 - 1680.0 * tau + 2100.0 * tau**2 - 840.0 * tau**3)
        return s, v, a
    profile.peak = 35.0 / 16.0  # type: ignore[attr-defined]
    return profile


def moves(t: np.ndarray, rng: np.random.Generator, centre: float, span: float, speed: float,
          shape: str) -> Reference:
    """Point-to-point moves between random targets, alternating direction, with dwells.

    ``shape``: "trapezoid" (acceleration over 10-50 % of a move, dwell up to 0.8 s),
    "scurve" (jerk-limited) or "sweep" (trapezoid, acceleration over 3-10 %, no dwell,
    from one end of the range to the other)."""
    q, qd, qdd = np.full_like(t, centre), np.zeros_like(t), np.zeros_like(t)
    now, pos = float(t[0]) + float(rng.uniform(0.1, 0.5)), centre
    direction = 1.0 if rng.uniform() < 0.5 else -1.0
    while now < t[-1]:
        if shape == "sweep":
            target = centre + direction * span
            profile = _trapezoid_profile(float(rng.uniform(0.03, 0.1)))
            dwell = 0.0
        else:
            target = centre + direction * span * float(rng.uniform(0.2, 1.0))
            if shape == "scurve":
                profile = _scurve_profile()
            else:
                profile = _trapezoid_profile(float(rng.uniform(0.1, 0.5)))
            dwell = float(rng.uniform(0.0, 0.8))
        distance = target - pos
        duration = max(abs(distance) * profile.peak / speed, 0.05)  # type: ignore[attr-defined]
        inside = (t >= now) & (t < now + duration)
        s, v, a = profile((t[inside] - now) / duration)
        q[inside] = pos + distance * s
        qd[inside] = distance * v / duration
        qdd[inside] = distance * a / duration**2
        later = t >= now + duration
        q[later] = target
        qd[later] = 0.0
        qdd[later] = 0.0
        now += duration + dwell
        pos = target
        direction = -direction
    return Reference(t, q, qd, qdd)
