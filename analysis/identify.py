"""A two-mass drive-train model fitted to a collocated FRF: where is the compliance?

Torque on mass ``J_a`` (the motor, reflected), angle measured on ``J_a``, a spring
``k`` with damper ``c`` to mass ``J_b`` (the load):

    P(s) = (J_b s^2 + c s + k) / (s^2 (J_a J_b s^2 + c (J_a + J_b) s + k (J_a + J_b)))

sampled as the loop sees it (zero-order hold and ``delay`` whole samples). The
anti-resonance ``sqrt(k/J_b)`` is the compliance a thesis-style FRF shows as a dip of
the collocated response (SERGIO's wheels in the air: 8 Hz, thesis 2.3.2); the resonance
``sqrt(k (1/J_a + 1/J_b))`` follows it. Fitted by least squares on the complex
logarithm (dB and phase alike) where the coherence is good.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from .errors import AnalysisError
from .lti import sampled_response


@dataclass
class TwoMass:
    """The fitted model (units of the FRF: e.g. kg m^2, Nm/rad, Nm s/rad at the wheel)."""
    j_a: float
    j_b: float
    k: float
    c: float
    delay: int
    rms_error_db: float

    @property
    def antiresonance(self) -> float:
        """[Hz] sqrt(k/J_b)/(2 pi)."""
        return math.sqrt(self.k / self.j_b) / (2 * math.pi)

    @property
    def resonance(self) -> float:
        """[Hz] sqrt(k (1/J_a + 1/J_b))/(2 pi)."""
        return math.sqrt(self.k * (1 / self.j_a + 1 / self.j_b)) / (2 * math.pi)

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C): states [theta_a, theta_b, omega_a, omega_b], torque in, theta_a out."""
        return _state_space(self.j_a, self.j_b, self.k, self.c)


def _state_space(ja: float, jb: float, k: float, c: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                  [-k / ja, k / ja, -c / ja, c / ja], [k / jb, -k / jb, c / jb, -c / jb]], dtype=float)
    b = np.array([[0.0], [0.0], [1.0 / ja], [0.0]])
    cc = np.array([[1.0, 0.0, 0.0, 0.0]])
    return a, b, cc


def _response(x: np.ndarray, f: np.ndarray, ts: float, delay: int) -> np.ndarray:
    ja, jb, k, c = np.exp(x)
    a, b, cc = _state_space(ja, jb, k, c)
    return sampled_response(a, b, cc, ts, f, delay)[0, 0]


def fit_two_mass(f: np.ndarray, p: np.ndarray, ts: float, weight: np.ndarray | None = None,
                 delays: range = range(0, 6)) -> TwoMass:
    """Fit the two-mass model to the SISO FRF ``p`` at ``f`` [Hz] (weights: e.g. the
    coherence, 0 drops a point), trying each whole-sample delay in ``delays``.

    The two mass lines give the total and the motor-side inertia; a grid over the
    anti-resonance frequency and damping gives the start of a least-squares fit of the
    sampled model (the cost has local minima, so the grid matters).
    """
    f = np.asarray(f, dtype=float)
    p = np.asarray(p, dtype=complex)
    w = np.ones(f.size) if weight is None else np.asarray(weight, dtype=float)
    use = (w > 0) & np.isfinite(p) & (np.abs(p) > 0) & (f > 0)
    if use.sum() < 8:
        raise AnalysisError("too few good FRF points (coherence) to fit a two-mass model")
    f, p, w = f[use], p[use], np.sqrt(w[use])
    # the mass line 1/(J s^2) as the sampled loop sees it, hold included
    z = np.exp(2j * np.pi * f * ts)
    j_eq = np.abs(ts ** 2 * (z + 1) / (2 * (z - 1) ** 2)) / np.abs(p)
    # the mass lines from the lowest and highest fifth of the band (in decades)
    logf = np.log(f)
    low = logf <= logf[0] + 0.2 * (logf[-1] - logf[0])
    high = logf >= logf[-1] - 0.2 * (logf[-1] - logf[0])
    j_low, j_high = float(np.max(j_eq[low])), float(np.median(j_eq[high]))
    if not j_low > j_high > 0:
        raise AnalysisError("the FRF does not look like a two-mass drive train: its mass line "
                            "is not heavier at low than at high frequencies")

    def params(j: float, ja: float, fz: float, zeta: float) -> np.ndarray:
        jb = j - ja
        k = jb * (2 * np.pi * fz) ** 2
        return np.log([ja, jb, k, 2 * zeta * np.sqrt(k * jb)])

    def residual(x: np.ndarray, delay: int) -> np.ndarray:
        r = np.log(_response(x, f, ts, delay) / p)
        return np.concatenate([w * r.real, w * np.angle(np.exp(1j * r.imag))])

    grid = [params(j, j_high, fz, zeta) for fz in np.geomspace(f[0], f[-1], 16)
            for zeta in (0.05, 0.2, 0.5) for j in (0.6 * j_low, j_low, 1.3 * j_low) if j > j_high]
    costs = {delay: np.array([float(np.sum(residual(x, delay) ** 2)) for x in grid]) for delay in delays}
    lowest = min(c.min() for c in costs.values())
    best: TwoMass | None = None
    best_cost = np.inf
    for delay, cost in costs.items():
        if cost.min() > 20 * lowest:
            continue                  # a wrong delay: not worth refining
        for i in np.argsort(cost)[:2]:
            fit = scipy.optimize.least_squares(residual, grid[i], args=(delay,), method="lm",
                                               xtol=1e-10, ftol=1e-10, gtol=1e-10, max_nfev=2000)
            if 2 * fit.cost >= best_cost:
                continue
            ja, jb, k, c = np.exp(fit.x)
            err = np.log(_response(fit.x, f, ts, delay) / p).real * 20 / np.log(10)
            best = TwoMass(float(ja), float(jb), float(k), float(c), delay,
                           float(np.sqrt(np.mean(err ** 2))))
            best_cost = 2 * fit.cost
    assert best is not None
    return best
