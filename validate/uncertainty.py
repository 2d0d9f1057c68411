"""Standard errors of the extended model's parameters, from the fit's Jacobian.

The covariance of the free coefficients is sigma^2 (J^T J)^-1, J the derivative of
the modelled effort on the fit samples with respect to them (numerically: it covers
the delay, the ripple period and load friction's dependence on gravity alike), and
sigma^2 the noise level the significance tests use (statistics.test_variance: on a
band-limited log the filtered noise's low-frequency power, which is what a slowly
varying column picks up). The reported parameters' errors follow by the chain rule
(gravity and ripple amplitude and phase from their two linear coefficients). A 95 %
interval is +-1.96 standard errors: a linearisation, fair where the error is small
against the parameter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from validate.basis import predict
from validate.derivatives import States
from validate.model import LINEAR, EffortModel

Z95 = 1.959964


@dataclass(frozen=True)
class Covariance:
    """Covariance of the free coefficients (names as in model.coefficients())."""

    names: tuple[str, ...]
    matrix: np.ndarray

    def std(self, name: str) -> float:
        """Standard error of one coefficient (0 if it was not free)."""
        if name not in self.names:
            return 0.0
        i = self.names.index(name)
        return float(math.sqrt(max(self.matrix[i, i], 0.0)))

    def correlation(self, a: str, b: str) -> float:
        """Correlation of two free coefficients' estimates (0 if either was not free)."""
        if a not in self.names or b not in self.names:
            return 0.0
        i, j = self.names.index(a), self.names.index(b)
        d = math.sqrt(self.matrix[i, i] * self.matrix[j, j])
        return float(self.matrix[i, j] / d) if d > 0 else 0.0

    def of(self, gradient: dict[str, float]) -> float:
        """Standard error of a function of the coefficients with this gradient."""
        g = np.array([gradient.get(n, 0.0) for n in self.names])
        return float(math.sqrt(max(float(g @ self.matrix @ g), 0.0)))


def _step(name: str, value: float, states: States) -> float:
    if name == "delay":
        return 0.05 * float(np.median(np.diff(states.t))) if states.n > 1 else 1e-4
    return 1e-6 * max(abs(value), 1e-3) if name == "ripple_period" else 1e-4 * max(abs(value), 1.0)


def covariance(states: States, model: EffortModel, free: frozenset[str], mask: np.ndarray,
               noise: float) -> Covariance:
    """Covariance of the ``free`` coefficients of ``model`` fitted on ``mask``."""
    coef = model.coefficients()
    names = tuple(n for n in (*LINEAR, "delay", "ripple_period") if n in free)
    if not names or not mask.any():
        return Covariance(names, np.zeros((len(names), len(names))))
    columns = []
    for name in names:
        h = _step(name, coef[name], states)
        up = predict(model.with_coefficients({name: coef[name] + h}), states)[mask]
        down = predict(model.with_coefficients({name: coef[name] - h}), states)[mask]
        columns.append((up - down) / (2.0 * h))
    jac = np.column_stack(columns)
    scale = np.linalg.norm(jac, axis=0)
    scale[scale == 0.0] = 1.0
    normal = (jac / scale).T @ (jac / scale)
    inverse = np.linalg.pinv(normal, rcond=1e-12) / np.outer(scale, scale)
    return Covariance(names, noise * inverse)


_POLAR = {"gravity": ("grav_a", "grav_b"), "ripple": ("ripple_s", "ripple_c")}


def parameter_errors(reports: tuple[str, ...], model: EffortModel, cov: Covariance
                     ) -> dict[str, float]:
    """Standard errors of reported parameters (e.g. ``gravity.phase``, ``coulomb``)."""
    coef = model.coefficients()
    out = {}
    for name in reports:
        group, _, part = name.partition(".")
        if group in _POLAR and part in ("amplitude", "phase"):
            a_name, b_name = _POLAR[group]
            a, b = coef[a_name], coef[b_name]
            r2 = a * a + b * b
            if r2 <= 0.0:
                out[name] = math.inf if (cov.std(a_name) or cov.std(b_name)) else 0.0
                continue
            r = math.sqrt(r2)
            gradient = ({a_name: a / r, b_name: b / r} if part == "amplitude"
                        else {a_name: -b / r2, b_name: a / r2})
            out[name] = cov.of(gradient)
        elif name == "ripple.period":
            out[name] = cov.std("ripple_period")
        else:
            out[name] = cov.std(name)
    return out


def interval(value: float, error: float) -> list[float]:
    """The 95 % interval of a parameter with this standard error."""
    return [value - Z95 * error, value + Z95 * error]
