"""Loop analysis from a measured plant and a controller: margins per direction (thesis
table 2.1) and the MIMO stability criterion of a decentralised controller (eqs. 2.17-2.19).

Conventions (TU/e, and the thesis): the open loop of direction i is ``L_i = P_ii C_i``;
its *bandwidth* is the lowest frequency where ``|L_i| = 1`` (the 0 dB crossover); the
*phase margin* ``180 deg + arg L_i`` there (the smallest over all crossovers); the
*modulus margin* the peak of the sensitivity ``max |1/(1 + L_i)|``, quoted in dB (below
6 dB is the usual rule; table 2.1's 4.8 / 5.2 / 4.8 and the torso's "5 dB"), equal to
1 / (shortest distance of the Nyquist curve to -1); the *gain margin* ``1/|L_i|`` where
the phase crosses -180 deg (the smallest above 0 dB: a crossing below the bandwidth of
a conditionally stable loop tells how far the gain may drop instead). python-control's
``frd`` and ``stability_margins`` do the work: they interpolate the measured points
smoothly, so crossovers fall between them.
A measured FRF only tells about its own band: the margins are those within it.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from .errors import AnalysisError
from .mu import mu_lower_at, mu_upper_all


@dataclass
class Margins:
    """The numbers of one SISO loop, frequencies in Hz, margins as named."""
    bandwidth: float                   # [Hz] lowest 0 dB crossover (NaN: none in the band)
    phase_margin: float                # [deg] smallest over the crossovers
    phase_margin_at: float             # [Hz]
    gain_margin_db: float              # [dB] smallest over the -180 deg crossings with |L| < 1
    gain_margin_at: float              # [Hz]
    modulus_margin_db: float           # [dB] peak of |S|
    modulus_margin_at: float           # [Hz]
    stability_margin: float            # [-] 1/max|S|: shortest distance to -1
    crossovers: list[float] = field(default_factory=list)   # [Hz] every 0 dB crossover

    def as_dict(self) -> dict[str, float | list[float]]:
        """For the JSON report."""
        return dict(self.__dict__)


def siso_margins(f: np.ndarray, loop: np.ndarray) -> Margins:
    """Margins of the open loop ``loop`` measured at ``f`` [Hz] (f > 0, increasing)."""
    import control

    f = np.asarray(f, dtype=float)
    loop = np.asarray(loop, dtype=complex)
    ok = np.isfinite(loop) & (f > 0)
    if ok.sum() < 4:
        raise AnalysisError("fewer than 4 usable frequencies in the open loop")
    f, loop = f[ok], loop[ok]
    w = 2 * np.pi * f
    sys = control.frd(loop, w, smooth=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gm, pm, sm, w180, wc, ws = control.stability_margins(sys, returnall=True)
    # the sensitivity peak: python-control's minimum distance to -1 between the points,
    # or the grid's own peak if that is higher
    s_grid = np.abs(1.0 / (1.0 + loop))
    stab, at_s = 1.0 / float(s_grid.max()), float(f[np.argmax(s_grid)])
    sm, ws = np.asarray(sm, dtype=float), np.asarray(ws, dtype=float)
    if sm.size and sm.min() < stab:
        stab, at_s = float(sm.min()), float(ws[np.argmin(sm)] / (2 * np.pi))
    wc, pm = np.asarray(wc, dtype=float), np.asarray(pm, dtype=float)
    order = np.argsort(wc)
    wc, pm = wc[order], pm[order]
    crossovers = (wc / (2 * np.pi)).tolist()
    if wc.size:
        worst = int(np.argmin(pm))
        pmargin, pm_at, bandwidth = float(pm[worst]), crossovers[worst], crossovers[0]
    else:
        pmargin, pm_at, bandwidth = math.inf, math.nan, math.nan
    # the gain margin: how much the gain may grow, at the -180 deg crossings where |L| < 1
    # (a crossing with |L| > 1, below the bandwidth of a conditionally stable loop, says
    # how much it may shrink instead: not what table 2.1 means)
    gm, w180 = np.asarray(gm, dtype=float), np.asarray(w180, dtype=float)
    up = gm > 1.0
    if up.any():
        k = int(np.flatnonzero(up)[np.argmin(gm[up])])
        gmargin, gm_at = 20 * math.log10(gm[k]), float(w180[k] / (2 * np.pi))
    else:
        gmargin, gm_at = math.inf, math.nan
    return Margins(bandwidth, pmargin, pm_at, gmargin, gm_at, -20 * math.log10(stab), at_s, stab,
                   crossovers)


def differentiator(f: np.ndarray, ts: float) -> np.ndarray:
    """The backward difference (1 - z^-1)/Ts at ``f``: what a finite-difference velocity
    (``SOEM::ReadEncoders.vel``) makes of the measured positions."""
    return (1.0 - np.exp(-2j * np.pi * np.asarray(f) * ts)) / ts


@dataclass
class MimoCheck:
    """Eq. 2.17 per frequency: ``sigma_max(T~)`` against ``1/mu(E_T)``."""
    f: np.ndarray
    sigma_t: np.ndarray           # sigma_max of the diagonal closed loop T~
    mu_lower: np.ndarray          # lower bound of mu(E_T) (NaN where not computed)
    mu_upper: np.ndarray          # upper bound of mu(E_T), diagonal structure: what 2.17 uses

    @property
    def product(self) -> np.ndarray:
        """``sigma_max(T~) mu(E_T)`` (upper bound): below 1 at every frequency means stable."""
        return self.sigma_t * self.mu_upper

    def worst(self) -> tuple[float, float]:
        """The largest product and its frequency [Hz]."""
        k = int(np.nanargmax(self.product))
        return float(self.product[k]), float(self.f[k])

    def satisfied(self) -> bool:
        """Whether eq. 2.17 holds over the whole band."""
        return bool(np.all(self.product < 1.0))


def mimo_check(f: np.ndarray, p: np.ndarray, c: np.ndarray) -> MimoCheck:
    """The criterion of thesis 2.4.3 (Skogestad & Postlethwaite, decentralised control):
    closed-loop stability if ``sigma_max(T~) < 1/mu(E_T)`` at every frequency, with
    ``T~ = P~ C (I + P~ C)^-1`` the complementary sensitivity of the diagonal loops and
    ``E_T = (P - P~) P~^-1`` (eq. 2.19), P~ the diagonal of P.

    (Eq. 2.18 as printed, ``(I + P~ C)^-1``, is the sensitivity; the theorem in Skogestad
    & Postlethwaite's chapter on decentralised control uses the complementary
    sensitivity, as here.) It also
    needs each loop stable on its own and P, P~ with as many unstable poles; a measured
    FRF cannot show those, the Nyquist plots of the loops and the plant model can.

    ``p`` (n, n, nf) in the controller's space, ``c`` (n, nf) the controllers.
    """
    n = p.shape[0]
    if p.shape[1] != n or c.shape[0] != n:
        raise AnalysisError(f"the MIMO check needs a square plant and one controller per "
                            f"direction, got {p.shape[0]} x {p.shape[1]} and {c.shape[0]}")
    diag = np.stack([p[i, i] for i in range(n)])
    loops = diag * c
    t = loops / (1.0 + loops)
    sigma_t = np.max(np.abs(t), axis=0)
    e = np.empty_like(p)
    with np.errstate(divide="ignore", invalid="ignore"):
        for i in range(n):
            for j in range(n):
                e[i, j] = 0.0 if i == j else p[i, j] / diag[j]
    # the lower bound (to show how tight the upper one is) at a few log-spaced frequencies
    # and where the criterion is tightest
    f = np.asarray(f, dtype=float)
    upper, scalings = mu_upper_all(e, scalings=True)
    picks = list(np.unique(np.searchsorted(f, np.geomspace(f[0], f[-1], 24)).clip(0, f.size - 1)))
    product = sigma_t * upper
    if np.isfinite(product).any():
        picks += list(np.argsort(np.where(np.isfinite(product), product, -np.inf))[-3:])
    lower = mu_lower_at(e, upper, np.array(picks), scalings)
    return MimoCheck(f, sigma_t, lower, upper)
