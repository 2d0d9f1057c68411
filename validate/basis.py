"""The regressors of the effort model at (time-shifted) states, and the model prediction."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from validate.derivatives import States
from validate.model import LINEAR, EffortModel


def shifted(states: States, delay: float, mask: np.ndarray | None = None
            ) -> tuple[np.ndarray | None, np.ndarray, np.ndarray, np.ndarray]:
    """Return q, qd, qdd and the direction velocity (States.direction_velocity) at t + delay
    (interpolated within each segment), at ``mask`` samples.

    A band-limited log is sampled at a few times its band only: there the interpolation is
    a cubic spline (a straight line between samples would cut the top of the band by a
    few per cent, which an inertia error then makes up for)."""
    series = [states.q, states.qd, states.qdd, states.direction_velocity]
    if mask is None and delay != 0.0:
        memo = states.splines.get("shifted")
        if memo is not None and memo[0] == delay:
            return memo[1]
        out = shifted(states, delay, np.ones(states.n, dtype=bool))
        states.splines["shifted"] = (delay, out)     # the fits ask for one delay many times
        return out
    if delay == 0.0:
        if mask is None:
            return tuple(series)  # type: ignore[return-value]
        return tuple(None if x is None else x[mask] for x in series)  # type: ignore[return-value]
    chosen = np.arange(states.n) if mask is None else np.nonzero(mask)[0]
    out = [None if x is None else np.empty(chosen.size) for x in series]
    smooth = any(c.filtered for c in states.conditioning)
    bounds = np.searchsorted(chosen, [seg.start for seg in states.segments] + [states.n])
    for seg, lo, hi in zip(states.segments, bounds[:-1], bounds[1:]):
        if hi <= lo:
            continue
        at = states.t[chosen[lo:hi]] + delay
        for target, x in zip(out, series):
            if target is not None:
                target[lo:hi] = _interpolate(states, x, seg, at, smooth)
    return tuple(out)  # type: ignore[return-value]


def _interpolate(states: States, x: np.ndarray, seg: slice, at: np.ndarray, smooth: bool
                 ) -> np.ndarray:
    ts = states.t[seg]
    if not smooth or ts.size < 4:
        return np.interp(at, ts, x[seg])
    key = (id(x), seg.start, seg.stop)
    entry = states.splines.get(key)
    if entry is None or entry[0] is not x:
        entry = (x, CubicSpline(ts, x[seg], extrapolate=False))   # x kept: its id stays its own
        states.splines[key] = entry
    return entry[1](np.clip(at, ts[0], ts[-1]))


def _gravity_at(states: States, delay: float, mask: np.ndarray | None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The states' own gravity columns (fixed, a, b) at t + delay, at ``mask`` samples."""
    columns = states.gravity_columns
    chosen = np.arange(states.n) if mask is None else np.nonzero(mask)[0]
    smooth = any(c.filtered for c in states.conditioning)
    if delay == 0.0:
        return tuple(c[chosen] for c in columns)
    out = tuple(np.empty(chosen.size) for _ in columns)
    bounds = np.searchsorted(chosen, [seg.start for seg in states.segments] + [states.n])
    for seg, lo, hi in zip(states.segments, bounds[:-1], bounds[1:]):
        if hi > lo:
            at = states.t[chosen[lo:hi]] + delay
            for target, column in zip(out, columns):
                target[lo:hi] = _interpolate(states, column, seg, at, smooth)
    return out


#: Columns that are not linear in the band-limited states: on a filtered log each gets the
#: effort's own low-pass, so that both sides of the comparison saw the same filter.
NONLINEAR_COLUMNS = ("coulomb", "coulomb_pos", "coulomb_neg", "viscous_pos", "viscous_neg",
                     "grav_a", "grav_b", "load_friction", "ripple_s", "ripple_c")


def regressors(
    states: States, delay: float, ripple_period: float, grav_a: float, grav_b: float,
    mask: np.ndarray | None = None, needed: tuple[str, ...] | None = None,
) -> dict[str, np.ndarray]:
    """Return one column per linear coefficient (at ``mask`` samples); load uses the given gravity.

    ``needed`` names the columns the caller uses (default all): only those are filtered."""
    if mask is not None and any(c.filtered for c in states.conditioning):
        full = regressors(states, delay, ripple_period, grav_a, grav_b, None, needed)
        return {name: col[mask] for name, col in full.items()}
    cols = _columns(states, delay, ripple_period, grav_a, grav_b, mask)
    if mask is None and any(c.filtered for c in states.conditioning):
        for name in NONLINEAR_COLUMNS:
            if (needed is None or name in needed) and np.any(cols[name]):
                cols[name] = states.smooth(cols[name])
        if states.comparison:
            for name in cols:
                if (needed is None or name in needed) and np.any(cols[name]):
                    cols[name] = states.compared(cols[name])
    return cols


def _columns(
    states: States, delay: float, ripple_period: float, grav_a: float, grav_b: float,
    mask: np.ndarray | None,
) -> dict[str, np.ndarray]:
    q, qd, qdd, v = shifted(states, delay, mask)
    eps = states.eps if mask is None else states.eps[mask]
    pos = (v > eps).astype(float)
    neg = (v < -eps).astype(float)
    sign = pos - neg
    zeros = np.zeros_like(qd)
    cols: dict[str, np.ndarray] = {
        "inertia": qdd,
        "viscous": qd,
        "coulomb": sign,
        "offset": np.ones_like(qd),
        "coulomb_pos": pos,
        "coulomb_neg": -neg,
        "viscous_pos": pos * v,
        "viscous_neg": neg * v,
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
    used = tuple(name for name in LINEAR if coef[name] != 0.0)
    cols = regressors(states, coef["delay"], coef["ripple_period"], coef["grav_a"], coef["grav_b"],
                      needed=used)
    out = np.zeros(states.n)
    for name in LINEAR:
        if coef[name] != 0.0:
            out += coef[name] * cols[name]
    return out
