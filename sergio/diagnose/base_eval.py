"""The base residual of a parameter set: nuisance projection, prewhitening, normalisation.

The residual (logged minus nominal effort, low-passed, at twice the cut-off) is
fitted per direction after projecting out that direction's nuisance columns
(the free responses after stick/slip events); each direction is prewhitened by
an AR(2) of its residual and normalised by its white-noise level, so the
chi-square test of the axis mode applies to the stacked residual. Actuator
offsets are the only linear cause parameters; they are solved jointly over the
directions (Schur complement of the nuisance).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg

from sergio.diagnose.base_model import (Constants, Motion, cutoff, filtered, measured_effort,
                                        model_effort, nuisance)

BLOCKS, HELD_OUT = 8, (2, 5)


@dataclass(frozen=True)
class Params:
    """The base parameters the causes change (totals)."""

    stiffness: float
    rho: float
    delay: float
    offset: str = "none"          # none | wheel1..wheel4 | general


@dataclass
class Fit:
    """A fitted parameter set: normalised rss on the fit rows, per-direction residuals."""

    params: Params
    rss: float
    residuals: list[np.ndarray]       # per direction, on its fit rows
    theta: np.ndarray                 # linear offset coefficients
    hold_rss: float = 0.0


class Evaluator:
    """Residuals of parameter sets on one log, with the expensive parts cached."""

    def __init__(self, m: Motion, c: Constants, effort: np.ndarray, offset_columns: np.ndarray,
                 fit_rows: list[np.ndarray], hold_rows: list[np.ndarray]) -> None:
        self.m, self.c, self.effort = m, c, effort
        self.offset_columns = offset_columns     # 3 x 4: robot-space force per bit of each wheel
        self.fit_rows, self.hold_rows = fit_rows, hold_rows
        self.sigma = np.ones(3)
        self.ar = [np.zeros(2) for _ in range(3)]   # per direction: the residual's AR(2)
        self._model = lru_cache(maxsize=64)(self._model_uncached)
        self._measured = lru_cache(maxsize=256)(self._measured_uncached)
        self._bases: dict[tuple, list[np.ndarray]] = {}
        self.noise_factor: float | None = None   # see noise_factor(), computed when needed

    def _model_uncached(self, stiffness: float, rho: float) -> tuple[np.ndarray, list[np.ndarray]]:
        y = model_effort(self.m, self.c, stiffness, rho)[self.m.rows]
        return y, [nuisance(self.m, self.c, i, stiffness, rho) for i in range(3)]

    def _measured_uncached(self, delay: float) -> np.ndarray:
        return measured_effort(self.m, self.effort, delay)[self.m.rows]

    def set_ar(self, ar: list[np.ndarray]) -> None:
        """Use new whitening filters (forgets the projections made with the old ones)."""
        self.ar = ar
        self._bases.clear()

    def _basis(self, stiffness: float, rho: float, rows: list[np.ndarray], white: bool) -> list[np.ndarray]:
        """Per direction, an orthonormal basis of the (whitened) nuisance columns on ``rows``."""
        key = (stiffness, rho, white, tuple((r.size, int(r.sum())) for r in rows))
        if key not in self._bases:
            if len(self._bases) > 256:
                self._bases.clear()
            nuis = self._model(stiffness, rho)[1]
            self._bases[key] = [_orthonormal(whiten(nuis[i][rows[i]], rows[i], self.ar[i])
                                             if white else nuis[i][rows[i]]) for i in range(3)]
        return self._bases[key]

    def shared_columns(self, offset: str) -> list[np.ndarray]:
        """Per direction, the offset columns (rows x k) of the given offset mode."""
        n = self.m.rows.size
        if offset == "none":
            return [np.zeros((n, 0)) for _ in range(3)]
        if offset == "general":
            return [np.tile(np.eye(3)[i], (n, 1)) for i in range(3)]
        j = int(offset[-1]) - 1
        return [np.full((n, 1), self.offset_columns[i, j]) for i in range(3)]

    def _prepared(self, p: Params, rows: list[np.ndarray], white: bool,
                  theta: np.ndarray | None = None):
        r0 = self._measured(p.delay) - self._model(p.stiffness, p.rho)[0]
        shared = self.shared_columns(p.offset)
        if theta is None:
            theta = self._solve(r0, shared, self._basis(p.stiffness, p.rho, self.fit_rows, True))
        return r0, shared, theta, self._basis(p.stiffness, p.rho, rows, white)

    def _solve(self, r0: np.ndarray, shared: list[np.ndarray], bases: list[np.ndarray]) -> np.ndarray:
        k = shared[0].shape[1]
        if k == 0:
            return np.zeros(0)
        lhs, rhs = np.zeros((k, k)), np.zeros(k)
        for i in range(3):
            rows, q, a = self.fit_rows[i], bases[i], self.ar[i]
            s_i = _residual_of(whiten(shared[i][rows], rows, a), q) / self.sigma[i]
            y_i = _residual_of(whiten(r0[rows, i], rows, a), q) / self.sigma[i]
            lhs += s_i.T @ s_i
            rhs += s_i.T @ y_i
        return np.linalg.lstsq(lhs, rhs, rcond=None)[0]

    def _residuals(self, r0, shared, theta, bases, rows: list[np.ndarray], white: bool) -> list[np.ndarray]:
        out = []
        for i in range(3):
            y = r0[rows[i], i] - shared[i][rows[i]] @ theta
            if white:
                y = whiten(y, rows[i], self.ar[i])
            out.append(_residual_of(y, bases[i]))
        return out

    def evaluate(self, p: Params, with_hold: bool = False) -> Fit:
        """Fit the offsets (if any) and the nuisance; return the normalised, whitened fit."""
        r0, shared, theta, bases = self._prepared(p, self.fit_rows, True)
        residuals = [r / s for r, s in zip(self._residuals(r0, shared, theta, bases, self.fit_rows, True),
                                           self.sigma)]
        fit = Fit(p, float(sum(r @ r for r in residuals)), residuals, theta)
        if with_hold:
            hold = self._basis(p.stiffness, p.rho, self.hold_rows, True)
            res = self._residuals(r0, shared, theta, hold, self.hold_rows, True)
            fit.hold_rss = float(sum((r @ r) / s ** 2 for r, s in zip(res, self.sigma)))
        return fit

    def residual_rows(self, p: Params, rows: list[np.ndarray], white: bool = False,
                      theta: np.ndarray | None = None) -> list[np.ndarray]:
        """Physical residuals (not normalised) on given rows, nuisance refitted there;
        ``white``: prewhitened with the current AR model; ``theta``: offsets fitted
        elsewhere (another log), else fitted on this log's fit rows."""
        r0, shared, theta, bases = self._prepared(p, rows, white, theta)
        return self._residuals(r0, shared, theta, bases, rows, white)


def _orthonormal(columns: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the columns with support (rows x k)."""
    if columns.shape[1] == 0 or columns.shape[0] == 0:
        return np.zeros((columns.shape[0], 0))
    norms = np.linalg.norm(columns, axis=0)
    keep = norms > 1e-12 * max(float(norms.max()), 1e-300)
    if not keep.any():
        return np.zeros((columns.shape[0], 0))
    # pivoted QR: as robust as an SVD for nearly dependent columns, ten times faster
    q, r, _ = scipy.linalg.qr(columns[:, keep] / norms[keep], mode="economic", pivoting=True)
    diag = np.abs(np.diag(r))
    return q[:, diag > 1e-7 * diag[0]]


def _residual_of(y: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``y`` (vector or rows x k) minus its projection on the orthonormal ``q``."""
    if q.shape[1] == 0:
        return y
    return y - q @ (q.T @ y)


def whiten(v: np.ndarray, idx: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Apply the AR(2) whitening filter ``1 - a1 B - a2 B^2`` along consecutive rows."""
    if not np.any(a) or v.shape[0] < 3:
        return v
    out = v.copy()
    one = np.zeros(idx.size, dtype=bool)
    two = np.zeros(idx.size, dtype=bool)
    one[1:] = np.diff(idx) == 1
    two[2:] = one[2:] & one[1:-1]
    out[1:][one[1:]] -= a[0] * v[:-1][one[1:]]
    out[2:][two[2:]] -= a[1] * v[:-2][two[2:]]
    return out


def ar2(residuals: list[np.ndarray], rows: list[np.ndarray]) -> list[np.ndarray]:
    """Per direction, Yule-Walker AR(2) coefficients of residuals on consecutive rows."""
    out = []
    for r, idx in zip(residuals, rows):
        one = np.nonzero(np.diff(idx) == 1)[0]
        two = np.nonzero((np.diff(idx)[1:] == 1) & (np.diff(idx)[:-1] == 1))[0]
        if r.size < 20 or one.size < 10 or two.size < 10:
            out.append(np.zeros(2))
            continue
        c0 = float(r @ r) / r.size
        c1 = float(r[one] @ r[one + 1]) / one.size
        c2 = float(r[two] @ r[two + 2]) / two.size
        r1, r2 = c1 / c0, c2 / c0
        den = 1.0 - r1 * r1
        a = np.array([r1 * (1.0 - r2) / den, (r2 - r1 * r1) / den]) if den > 1e-6 else np.zeros(2)
        # a mild correction of the noise colour, never a model of the structure
        scale = min(1.0, 0.8 / max(float(np.abs(a).sum()), 1e-12))
        out.append(a * scale)
    return out


def split_rows(m: Motion) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Per direction, the usable residual rows of the fit blocks and of the held-out blocks."""
    fit, hold = [], []
    block = np.minimum((np.arange(m.rows.size) * BLOCKS) // max(m.rows.size, 1), BLOCKS - 1)
    held = np.isin(block, HELD_OUT)
    for i in range(3):
        usable = m.usable[m.rows, i]
        fit.append(np.nonzero(usable & ~held)[0])
        hold.append(np.nonzero(usable & held)[0])
    return fit, hold


def white_sigma(residuals: list[np.ndarray], rows: list[np.ndarray]) -> np.ndarray:
    """Per direction, the white-noise level from second differences of consecutive rows."""
    out = np.ones(3)
    for i, (r, idx) in enumerate(zip(residuals, rows)):
        if r.size < 3:
            continue
        both = (np.diff(idx)[1:] == 1) & (np.diff(idx)[:-1] == 1)
        d2 = (r[2:] - 2 * r[1:-1] + r[:-2])[both]
        if d2.size:
            out[i] = max(float(np.sqrt(np.mean(d2 ** 2) / 6.0)), 1e-12)
    return out


def noise_factor(m: Motion) -> float:
    """Variance of low-passed white noise over its second-difference estimate at the rows."""
    w = np.random.default_rng(0).standard_normal(min(40000, max(4000, m.t.size)))
    step = int(m.rows[1] - m.rows[0]) if m.rows.size > 1 else 1
    y = filtered(np.ones(1), np.ones(1), w, m.fs, cutoff(m))[200::step]
    d2 = y[2:] - 2 * y[1:-1] + y[:-2]
    return float(np.var(y) / (np.mean(d2 ** 2) / 6.0))


def noise_sigma(ev: Evaluator, residuals: list[np.ndarray], rows: list[np.ndarray]) -> np.ndarray:
    """Per direction, the white-noise level of low-passed residuals at the rows."""
    if ev.noise_factor is None:
        ev.noise_factor = noise_factor(ev.m)
    return white_sigma(residuals, rows) * np.sqrt(ev.noise_factor)


def set_noise(ev: Evaluator, p: Params) -> None:
    """Prewhiten and normalise by the noise of ``p``'s residual (as the axis mode, per step).

    The residual is low-passed and its noise is not white (command quantisation, the
    loop's response to it): an AR(2) fitted to the residual whitens it mildly, and the
    white-noise level of the whitened residual normalises each direction."""
    ev.set_ar([np.zeros(2)] * 3)
    ev.set_ar(ar2(ev.residual_rows(p, ev.fit_rows), ev.fit_rows))
    ev.sigma = noise_sigma(ev, ev.residual_rows(p, ev.fit_rows, white=True), ev.fit_rows)


