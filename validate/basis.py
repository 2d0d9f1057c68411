"""The regressors of the effort model at (time-shifted) states, and the model prediction."""

from __future__ import annotations

import numpy as np

from validate.derivatives import States
from validate.model import LINEAR, EffortModel


def shifted(states: States, delay: float, mask: np.ndarray | None = None
            ) -> tuple[np.ndarray | None, np.ndarray, np.ndarray]:
    """Return q, qd, qdd at t + delay (interpolated within each segment), at ``mask`` samples."""
    if delay == 0.0:
        if mask is None:
            return states.q, states.qd, states.qdd
        return (None if states.q is None else states.q[mask]), states.qd[mask], states.qdd[mask]
    chosen = np.arange(states.n) if mask is None else np.nonzero(mask)[0]
    q = None if states.q is None else np.empty(chosen.size)
    qd, qdd = np.empty(chosen.size), np.empty(chosen.size)
    bounds = np.searchsorted(chosen, [seg.start for seg in states.segments] + [states.n])
    for seg, lo, hi in zip(states.segments, bounds[:-1], bounds[1:]):
        if hi <= lo:
            continue
        ts = states.t[seg]
        at = states.t[chosen[lo:hi]] + delay
        if q is not None:
            q[lo:hi] = np.interp(at, ts, states.q[seg])
        qd[lo:hi] = np.interp(at, ts, states.qd[seg])
        qdd[lo:hi] = np.interp(at, ts, states.qdd[seg])
    return q, qd, qdd


def _gravity_at(states: States, delay: float, mask: np.ndarray | None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The states' own gravity columns (fixed, a, b) at t + delay, at ``mask`` samples."""
    columns = states.gravity_columns
    chosen = np.arange(states.n) if mask is None else np.nonzero(mask)[0]
    if delay == 0.0:
        return tuple(c[chosen] for c in columns)
    out = tuple(np.empty(chosen.size) for _ in columns)
    bounds = np.searchsorted(chosen, [seg.start for seg in states.segments] + [states.n])
    for seg, lo, hi in zip(states.segments, bounds[:-1], bounds[1:]):
        if hi > lo:
            at = states.t[chosen[lo:hi]] + delay
            for target, column in zip(out, columns):
                target[lo:hi] = np.interp(at, states.t[seg], column[seg])
    return out


def regressors(
    states: States, delay: float, ripple_period: float, grav_a: float, grav_b: float,
    mask: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """Return one column per linear coefficient (at ``mask`` samples); load uses the given gravity."""
    q, qd, qdd = shifted(states, delay, mask)
    eps = states.eps if mask is None else states.eps[mask]
    pos = (qd > eps).astype(float)
    neg = (qd < -eps).astype(float)
    sign = pos - neg
    zeros = np.zeros_like(qd)
    cols: dict[str, np.ndarray] = {
        "inertia": qdd,
        "viscous": qd,
        "coulomb": sign,
        "offset": np.ones_like(qd),
        "coulomb_pos": pos,
        "coulomb_neg": -neg,
        "viscous_pos": pos * qd,
        "viscous_neg": neg * qd,
    }
    if q is None:
        cols.update(grav_a=zeros, grav_b=zeros, load_friction=zeros, ripple_s=zeros, ripple_c=zeros)
    else:
        if states.gravity_columns is not None:
            fixed, col_a, col_b = _gravity_at(states, delay, mask)
            cols["grav_a"], cols["grav_b"] = col_a, col_b
            cols["load_friction"] = np.abs(fixed + grav_a * col_a + grav_b * col_b) * sign
        else:
            cos_q, sin_q = np.cos(q), np.sin(q)
            cols["grav_a"], cols["grav_b"] = cos_q, -sin_q
            cols["load_friction"] = np.abs(grav_a * cos_q - grav_b * sin_q) * sign
        if ripple_period > 0.0:
            angle = 2.0 * np.pi * q / ripple_period
            cols["ripple_s"], cols["ripple_c"] = np.sin(angle), np.cos(angle)
        else:
            cols["ripple_s"], cols["ripple_c"] = zeros, zeros
    return cols


def predict(model: EffortModel, states: States) -> np.ndarray:
    """Evaluate the model's effort at every sample."""
    coef = model.coefficients()
    cols = regressors(states, coef["delay"], coef["ripple_period"], coef["grav_a"], coef["grav_b"])
    out = np.zeros(states.n)
    for name in LINEAR:
        if coef[name] != 0.0:
            out += coef[name] * cols[name]
    return out
