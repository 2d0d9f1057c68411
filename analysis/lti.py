"""Frequency responses of linear models as a sampled loop sees them, to compare with
measured FRFs: a continuous state space behind a zero-order hold, plus whole-sample
delays (the bus and the schedule), evaluated on the unit circle."""
from __future__ import annotations

import numpy as np
import scipy.linalg


def _expm(m: np.ndarray) -> np.ndarray:
    """exp(m) by a Taylor series with scaling and squaring: fast for the small systems a
    fit evaluates thousands of times (scipy's Pade has a large overhead there)."""
    norm = float(np.abs(m).sum(axis=1).max())
    if not np.isfinite(norm):
        return scipy.linalg.expm(m)
    squarings = max(0, int(np.ceil(np.log2(norm / 0.25)))) if norm > 0.25 else 0
    if squarings > 30:
        return scipy.linalg.expm(m)
    x = m / 2.0 ** squarings
    out = np.eye(m.shape[0])
    term = np.eye(m.shape[0])
    for k in range(1, 20):
        term = term @ x / k
        out = out + term
        if np.abs(term).max() <= 1e-17 * np.abs(out).max():
            break
    for _ in range(squarings):
        out = out @ out
    return out


def zoh(a: np.ndarray, b: np.ndarray, ts: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation (Phi, Gamma) of x' = A x + B u at ``ts``."""
    n, m = a.shape[0], b.shape[1]
    big = np.zeros((n + m, n + m))
    big[:n, :n] = a * ts
    big[:n, n:] = b * ts
    e = _expm(big)
    return e[:n, :n], e[:n, n:]


def sampled_response(a: np.ndarray, b: np.ndarray, c: np.ndarray, ts: float, f: np.ndarray,
                     delay: int = 0, d: np.ndarray | None = None) -> np.ndarray:
    """``z^-delay (C (zI - Phi)^-1 Gamma + D)`` at z = exp(j 2 pi f ts): shape
    (outputs, inputs, len(f))."""
    phi, gamma = zoh(a, b, ts)
    z = np.exp(2j * np.pi * np.asarray(f, dtype=float) * ts)
    # one batched solve for every frequency: exact also for the integrators' repeated
    # eigenvalue at z = 1, where a modal decomposition loses half the digits
    n = phi.shape[0]
    lhs = z[:, None, None] * np.eye(n)[None] - phi[None]
    g = np.einsum("ik,fkj->ijf", c, np.linalg.solve(lhs, np.broadcast_to(gamma, (z.size, *gamma.shape))))
    if d is not None:
        g = g + np.asarray(d)[:, :, None]
    return g * z[None, None, :] ** (-delay)
