"""The base's causes: parameter searches and the forward selection (the axis mode's tests).

Nonlinear parameters (delay, drive stiffness, wheel-radius ratio) are searched
on a grid and refined; an actuator offset is one wheel's (1 parameter) unless
the general robot-space offset (3) is significantly better.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np
from scipy import optimize

from sergio.diagnose.base_eval import Evaluator, Fit, Params, set_noise
from validate.statistics import ALPHA, MIN_GAIN, gain, p_value, significant


def search(cost: Callable[[float], float], lo: float, hi: float, points: int, log: bool = False) -> float:
    """Grid search, then bounded refinement around the best grid point."""
    grid = np.geomspace(lo, hi, points) if log else np.linspace(lo, hi, points)
    values = [cost(float(x)) for x in grid]
    i = int(np.argmin(values))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, points - 1)]
    if b <= a:
        return float(grid[i])
    best = optimize.minimize_scalar(lambda x: cost(float(x)), bounds=(a, b), method="bounded",
                                    options={"xatol": (b - a) * 1e-3})
    return float(best.x) if best.fun <= values[i] else float(grid[i])


@dataclass(frozen=True)
class Cause:
    """A base cause: the parameter it frees and how to search it."""

    name: str
    dof: int
    fit: Callable[["Evaluator", Params, Params], Params]   # (evaluator, current, nominal) -> new


def _fit_delay(ev: Evaluator, p: Params, nominal: Params) -> Params:
    hi = max(0.03, 12.0 / ev.m.fs)
    return replace(p, delay=search(lambda d: ev.evaluate(replace(p, delay=d)).rss, 0.0, hi, 31))


def _fit_stiffness(ev: Evaluator, p: Params, nominal: Params) -> Params:
    k0 = nominal.stiffness
    return replace(p, stiffness=search(lambda k: ev.evaluate(replace(p, stiffness=k)).rss,
                                       k0 / 4.0, k0 * 4.0, 25, log=True))


def _fit_radius(ev: Evaluator, p: Params, nominal: Params) -> Params:
    return replace(p, rho=search(lambda r: ev.evaluate(replace(p, rho=r)).rss, 0.9, 1.1, 21))


def _fit_offset(ev: Evaluator, p: Params, nominal: Params) -> Params:
    general = ev.evaluate(replace(p, offset="general"))
    singles = [ev.evaluate(replace(p, offset=f"wheel{j}")) for j in range(1, 5)]
    best = min(singles, key=lambda f: f.rss)
    # one channel explains it unless the general offset is significantly better
    if significant(best.rss, general.rss, 2, 1.0):
        return general.params
    return best.params


CAUSES: tuple[Cause, ...] = (
    Cause("actuator_offset", 1, _fit_offset),
    Cause("time_delay", 1, _fit_delay),
    Cause("drive_train_compliance", 1, _fit_stiffness),
    Cause("wheel_radius_error", 1, _fit_radius),
)


def dof(p: Params) -> int:
    """Offset parameters of a parameter set."""
    return {"none": 0, "general": 3}.get(p.offset, 1)


def apply_nominal(p: Params, nominal: Params, cause: str) -> Params:
    """``p`` with ``cause``'s parameter back at its nominal value."""
    if cause == "actuator_offset":
        return replace(p, offset="none")
    if cause == "time_delay":
        return replace(p, delay=nominal.delay)
    if cause == "drive_train_compliance":
        return replace(p, stiffness=nominal.stiffness)
    return replace(p, rho=nominal.rho)


@dataclass
class Step:
    """An accepted cause with the fit before and after it and the alternatives it beat."""

    cause: str
    before: Fit
    after: Fit
    p: float
    hold_gain: float
    alternatives: dict[str, float] = field(default_factory=dict)


def _refine(ev: Evaluator, p: Params, found: list[str], nominal: Params) -> Params:
    """One coordinate pass over the found nonlinear parameters, near their values."""
    for name in found:
        if name == "time_delay":
            step = 1.0 / ev.m.fs
            p = replace(p, delay=search(lambda d: ev.evaluate(replace(p, delay=d)).rss,
                                        max(0.0, p.delay - 3 * step), p.delay + 3 * step, 7))
        elif name == "drive_train_compliance":
            p = replace(p, stiffness=search(lambda k: ev.evaluate(replace(p, stiffness=k)).rss,
                                            p.stiffness / 1.15, p.stiffness * 1.15, 7, log=True))
        elif name == "wheel_radius_error":
            p = replace(p, rho=search(lambda r: ev.evaluate(replace(p, rho=r)).rss,
                                      p.rho - 0.01, p.rho + 0.01, 7))
    return p


def select(ev: Evaluator, nominal: Params) -> tuple[list[Step], Params]:
    """Greedy forward selection of the base causes (the axis mode's tests)."""
    p, found, steps = nominal, [], []
    for _ in CAUSES:
        set_noise(ev, p)
        before = ev.evaluate(p, with_hold=True)
        trials = []
        for cause in CAUSES:
            if cause.name in found:
                continue
            q = cause.fit(ev, p, nominal)
            after = ev.evaluate(q, with_hold=True)
            k = max(dof(q) - dof(p), 1) if cause.name == "actuator_offset" else 1
            hold = 1.0 - np.sqrt(after.hold_rss / before.hold_rss) if before.hold_rss > 0 else 0.0
            trials.append((cause.name, after, p_value(before.rss, after.rss, k, 1.0), hold))
        counting = [t for t in trials if t[2] < ALPHA and gain(before.rss, t[1].rss) >= MIN_GAIN
                    and t[3] >= MIN_GAIN / 2]
        if not counting:
            break
        name, after, pv, hold = min(counting, key=lambda t: t[1].rss)
        found.append(name)
        p = _refine(ev, after.params, found, nominal)
        after = ev.evaluate(p, with_hold=True)
        alternatives = {t[0]: gain(before.rss, t[1].rss) for t in sorted(trials, key=lambda t: t[1].rss)}
        steps.append(Step(name, before, after, pv, hold, alternatives))
    return steps, p


