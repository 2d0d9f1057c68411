"""Least-squares fit of the free parameters of an effort model, the rest held at their values.

The model is linear in all coefficients but three: the delay and the ripple
period are searched (grid, then bounded scalar refinement: variable
projection, the linear ones solved at every trial value), and load friction
is bilinear in the gravity coefficients, solved by alternating until the
gravity used inside |gravity effort| stops changing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from validate.basis import predict, regressors
from validate.derivatives import States
from validate.model import LINEAR, EffortModel

DELAY_GRID = 40          # grid points on each side of zero in the delay search
LOAD_ITERATIONS = 25


@dataclass(frozen=True)
class Fit:
    """A fitted model and its residual sum of squares on the fit mask."""

    model: EffortModel
    rss: float


def residual(model: EffortModel, states: States) -> np.ndarray:
    """Measured minus modelled effort at every sample."""
    return states.u - predict(model, states)


def _solve_linear(
    states: States, model: EffortModel, free: tuple[str, ...], mask: np.ndarray,
    delay: float, period: float,
) -> Fit:
    coef = model.coefficients()
    coef.update(delay=delay, ripple_period=period)
    bilinear = "load_friction" in free and ("grav_a" in free or "grav_b" in free)
    iterations = LOAD_ITERATIONS if bilinear else 1
    y = states.u[mask]
    needed = tuple(name for name in LINEAR if name in free or coef[name] != 0.0)
    cols = regressors(states, delay, period, coef["grav_a"], coef["grav_b"], mask, needed)
    for k in range(iterations):
        if k:   # only the load column depends on the gravity just solved for
            cols["load_friction"] = regressors(states, delay, period, coef["grav_a"], coef["grav_b"],
                                               mask, ("load_friction",))["load_friction"]
        fixed = np.zeros(y.size)
        for name in LINEAR:
            if name not in free and coef[name] != 0.0:
                fixed += coef[name] * cols[name]
        if free:
            matrix = np.column_stack([cols[name] for name in free])
            scale = np.linalg.norm(matrix, axis=0)
            usable = scale > 0.0
            solution = np.zeros(len(free))
            if usable.any():
                scaled = matrix[:, usable] / scale[usable]
                solution[usable] = _least_squares(scaled, y - fixed) / scale[usable]
            change = max(abs(solution[i] - coef[name]) for i, name in enumerate(free))
            coef.update(zip(free, solution))
            if bilinear and change <= 1e-7 * (1.0 + max(abs(s) for s in solution)):
                break
    if bilinear:
        cols["load_friction"] = regressors(states, delay, period, coef["grav_a"], coef["grav_b"],
                                           mask, ("load_friction",))["load_friction"]
    predicted = np.zeros(y.size)
    for name in LINEAR:
        if coef[name] != 0.0:
            predicted += coef[name] * cols[name]
    r = y - predicted
    return Fit(model.with_coefficients(coef), float(r @ r))


def _least_squares(matrix: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Least squares on unit-norm columns: normal equations (twenty times faster than an
    SVD on tall data), the SVD only when the columns are nearly dependent."""
    gram = matrix.T @ matrix
    eig = np.linalg.eigvalsh(gram)
    if eig[0] > 1e-8 * eig[-1]:
        return np.linalg.solve(gram, matrix.T @ y)
    return np.linalg.lstsq(matrix, y, rcond=None)[0]


def _search(cost, lo: float, hi: float, points: int) -> float:
    grid = np.linspace(lo, hi, points)
    values = [cost(x) for x in grid]
    i = int(np.argmin(values))
    step = (hi - lo) / (points - 1) if points > 1 else 0.0
    a, b = max(lo, grid[i] - step), min(hi, grid[i] + step)
    if b <= a:
        return float(grid[i])
    best = optimize.minimize_scalar(cost, bounds=(a, b), method="bounded",
                                    options={"xatol": max(step, 1e-12) * 1e-2})
    return float(best.x) if best.fun <= values[i] else float(grid[i])


def fit(
    states: States, model: EffortModel, free: frozenset[str], mask: np.ndarray,
    period_bracket: tuple[float, float] | None = None, wide: frozenset[str] = frozenset(),
) -> Fit:
    """Fit the ``free`` coefficients (names of LINEAR plus 'delay', 'ripple_period') on ``mask``.

    A delay named in ``wide`` is searched over the whole range around its
    current value; otherwise (a refit) only a few grid steps around it.
    """
    linear = tuple(name for name in LINEAR if name in free)
    delay, period = model.delay, model.ripple_period
    search_delay = "delay" in free
    search_period = "ripple_period" in free
    if search_period and period_bracket is None:
        period_bracket = (period * 0.98, period * 1.02)

    def at(d: float, p: float) -> Fit:
        return _solve_linear(states, model, linear, mask, d, p)

    rounds = 2 if (search_delay and search_period) else 1
    for _ in range(rounds):
        if search_period:
            lo, hi = period_bracket
            period = _search(lambda p: at(delay, p).rss, lo, hi, 9)
        if search_delay:
            if "delay" in wide or model.delay == 0.0:
                centre = model.delay
                lo, hi = centre - states.max_delay, centre + states.max_delay
                points = 2 * DELAY_GRID + 1
            else:
                step = states.max_delay / DELAY_GRID
                lo, hi, points = delay - 3 * step, delay + 3 * step, 7
            delay = _search(lambda d: at(d, period).rss, lo, hi, points)
    return at(delay, period)


def novelty(
    states: States, model: EffortModel, old: frozenset[str], new: tuple[str, ...], mask: np.ndarray
) -> float:
    """Return the smallest share of a new column's norm not explained by the old free columns.

    Near zero means the candidate is collinear with what is already free (for
    example an offset next to per-direction Coulomb terms on data that never
    stands still), so the data cannot tell them apart.
    """
    coef = model.coefficients()
    cols = regressors(states, coef["delay"], coef["ripple_period"], coef["grav_a"], coef["grav_b"],
                      mask)
    old_lin = [name for name in LINEAR if name in old and name not in new]
    basis = None
    if old_lin:
        matrix = np.column_stack([cols[name] for name in old_lin])
        keep = np.linalg.norm(matrix, axis=0) > 0.0
        if keep.any():
            u, s, _ = np.linalg.svd(matrix[:, keep] / np.linalg.norm(matrix[:, keep], axis=0),
                                    full_matrices=False)
            basis = u[:, s > 1e-9 * s[0]]
    share = 1.0
    for name in new:
        col = cols[name]
        norm = np.linalg.norm(col)
        if norm == 0.0:
            return 0.0
        rest = col - basis @ (basis.T @ col) if basis is not None else col
        share = min(share, float(np.linalg.norm(rest) / norm))
    return share
