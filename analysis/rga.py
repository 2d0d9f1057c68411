"""Interaction measures of a square MIMO frequency response (thesis 2.4.1).

``RGA(P) = P .* (P^-1)^T`` (eq. 2.12, element-wise product), and the RGA number
``sum |RGA(P) - I|`` (eq. 2.13): close to 0 where decentralised control of the pairing
on the diagonal is easy. A plant in wheel space becomes one in robot space by the
transformations around it, ``T_Rw^+ P T_tau,Rw`` (eq. 2.14): ``transform``.
"""
from __future__ import annotations

import numpy as np

from .errors import AnalysisError


def _per_frequency(p: np.ndarray) -> np.ndarray:
    return np.moveaxis(np.asarray(p), -1, 0)


def rga(p: np.ndarray) -> np.ndarray:
    """The RGA of ``p`` (n, n, nf) per frequency; NaN where P is singular."""
    pf = _per_frequency(p)
    if pf.ndim != 3 or pf.shape[1] != pf.shape[2]:
        raise AnalysisError(f"the RGA needs a square plant, got {pf.shape[1]} x {pf.shape[2]}")
    out = np.full(pf.shape, np.nan + 0j)
    for k, pk in enumerate(pf):
        if not np.all(np.isfinite(pk)):
            continue
        try:
            out[k] = pk * np.linalg.inv(pk).T
        except np.linalg.LinAlgError:
            pass
    return np.moveaxis(out, 0, -1)


def rga_number(p: np.ndarray) -> np.ndarray:
    """``sum_ij |RGA_ij - I_ij|`` per frequency (eq. 2.13)."""
    lam = rga(p)
    n = lam.shape[0]
    return np.sum(np.abs(lam - np.eye(n)[:, :, None]), axis=(0, 1))


def transform(p: np.ndarray, left: np.ndarray | None, right: np.ndarray | None) -> np.ndarray:
    """``left @ P @ right`` per frequency (either may be None: identity)."""
    pf = _per_frequency(p)
    if left is not None:
        left = np.asarray(left, dtype=float)
        if left.shape[1] != pf.shape[1]:
            raise AnalysisError(f"the output transformation is {left.shape[0]} x {left.shape[1]}, "
                                f"the plant has {pf.shape[1]} outputs")
        pf = left[None] @ pf
    if right is not None:
        right = np.asarray(right, dtype=float)
        if right.shape[0] != pf.shape[2]:
            raise AnalysisError(f"the input transformation is {right.shape[0]} x {right.shape[1]}, "
                                f"the plant has {pf.shape[2]} inputs")
        pf = pf @ right[None]
    return np.moveaxis(pf, 0, -1)
