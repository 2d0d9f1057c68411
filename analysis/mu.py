"""The structured singular value for a diagonal perturbation structure, by its bounds.

For ``n`` complex scalar blocks (the structure of a decentralised controller's closed
loop, ``diag(T~_1, ..., T~_n)``),

    max_U rho(U E)  =  mu(E)  <=  inf_D sigma_max(D E D^-1),

U diagonal unitary, D positive diagonal (Doyle 1982). Both sides are computed here per
frequency, as MATLAB's ``mussv`` does: the upper bound by minimising over ``log D`` (a
convex problem, so the minimum found is the bound), the lower bound by maximising the
spectral radius over the phases of U (a local maximum is still a valid lower bound).
For up to three blocks the upper bound *is* mu (Doyle 1982), so for SERGIO's
robot-space plant (x, y, phi) the two meet; for four wheels they are reported both.
"""
from __future__ import annotations

import numpy as np
import scipy.optimize


def _sigma(e: np.ndarray, logd: np.ndarray) -> float:
    d = np.exp(np.concatenate([[0.0], logd]))
    return float(np.linalg.norm(d[:, None] * e / d[None, :], 2))


def _sigma_grad(e: np.ndarray, logd: np.ndarray) -> tuple[float, np.ndarray]:
    """sigma_max(D E D^-1) and its gradient in log D: sigma (|u_i|^2 - |v_i|^2) for the
    top singular pair (u, v) (exact where the top singular value is simple)."""
    d = np.exp(np.concatenate([[0.0], logd]))
    u, s, vh = np.linalg.svd(d[:, None] * e / d[None, :])
    grad = s[0] * (np.abs(u[:, 0]) ** 2 - np.abs(vh[0]) ** 2)
    return float(s[0]), grad[1:]


def mu_upper(e: np.ndarray, start: np.ndarray | None = None) -> tuple[float, np.ndarray]:
    """``min_D sigma_max(D E D^-1)`` and the optimal ``log D`` (its first entry fixed at 0)."""
    n = e.shape[0]
    if n == 1:
        return float(abs(e[0, 0])), np.zeros(0)
    if not np.all(np.isfinite(e)):
        return float("nan"), np.zeros(n - 1)
    starts = [np.zeros(n - 1)]
    if start is not None and np.all(np.isfinite(start)):
        starts.append(start)
    # the Perron scaling of |E| is often close to optimal
    a = np.abs(e) + 1e-300
    w, v = np.linalg.eig(a)
    pv = np.abs(np.real(v[:, np.argmax(np.real(w))])) + 1e-12
    starts.append(np.log(pv[0] / pv[1:]) if n > 1 else np.zeros(0))
    best, best_x = np.inf, starts[0]
    for x0 in starts:
        value = _sigma(e, x0)
        if value < best:
            best, best_x = value, x0
    if best <= 0.0:
        return 0.0, best_x
    # convex in log D: descend along the gradient with an adaptive step (a kink, where the
    # top singular value is repeated, only slows it: the value is an upper bound anyway)
    x, (sigma, grad) = best_x, _sigma_grad(e, best_x)
    step = 0.5
    for _ in range(200):
        if np.abs(grad).max() <= 1e-9 * sigma:
            break
        for _ in range(40):
            trial = x - step * grad / sigma
            s_new, g_new = _sigma_grad(e, trial)
            if s_new < sigma:
                x, sigma, grad = trial, s_new, g_new
                step *= 1.5
                break
            step *= 0.5
        else:
            break
        if step < 1e-12:
            break
    return float(sigma), x


def _rho(e: np.ndarray, phases: np.ndarray) -> float:
    u = np.exp(1j * np.concatenate([[0.0], phases]))
    return float(np.max(np.abs(np.linalg.eigvals(u[:, None] * e))))


def mu_lower(e: np.ndarray, start: np.ndarray | None = None) -> tuple[float, np.ndarray]:
    """``max_U rho(U E)`` over diagonal unitary U, a local maximum from a few starts, and
    the phases found."""
    n = e.shape[0]
    if n == 1:
        return float(abs(e[0, 0])), np.zeros(0)
    if not np.all(np.isfinite(e)):
        return float("nan"), np.zeros(n - 1)
    starts = [np.zeros(n - 1), np.full(n - 1, np.pi)]
    if start is not None:
        starts.append(start)
    # aligning the phases of the first row's interactions is a good guess too
    starts.append(-np.angle(e[0, 1:] * e[1:, 0]) / 2)
    best, best_x = -np.inf, starts[0]
    for x0 in starts:
        res = scipy.optimize.minimize(lambda x: -_rho(e, x), x0, method="Nelder-Mead",
                                      options={"xatol": 1e-6, "fatol": 1e-12, "maxiter": 200 * n})
        if -res.fun > best:
            best, best_x = float(-res.fun), res.x
    return best, best_x


def mu_bounds(e: np.ndarray, lower_at: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bound of mu of ``e`` (n, n, nf) per frequency, warm-started along
    the frequency axis. The upper bound everywhere; the (costlier) lower bound at the
    indices ``lower_at`` (all when None), NaN elsewhere."""
    upper, x = mu_upper_all(e, scalings=True)
    return mu_lower_at(e, upper, lower_at, x), upper


#: Largest |log D| searched: 1e13 in either direction is far beyond any useful scaling.
_LOG_D_MAX = 30.0


def _batched(ef: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """sigma_max(D E D^-1), its gradient in log D and the top singular vectors, at every
    frequency at once."""
    d = np.exp(np.concatenate([np.zeros((x.shape[0], 1)), x], axis=1))
    u, s, vh = np.linalg.svd(d[:, :, None] * ef / d[:, None, :])
    grad = s[:, :1] * (np.abs(u[:, :, 0]) ** 2 - np.abs(vh[:, 0, :]) ** 2)
    return s[:, 0], grad[:, 1:], u[:, :, 0], vh[:, 0, :].conj()


def mu_upper_all(e: np.ndarray, scalings: bool = False):
    """The upper bound of mu of ``e`` (n, n, nf) at every frequency: a gradient descent in
    log D, all frequencies at once, each with its own adaptive step (the problem is convex
    in log D; at a kink, where the top singular value is repeated, the descent stops
    early, and the value found is still an upper bound). With ``scalings`` also the
    optimal log D per frequency (n - 1 entries, the first scaling being 1)."""
    ef = np.array(np.moveaxis(e, -1, 0), dtype=complex)
    nf, n = ef.shape[0], ef.shape[1]
    if n == 1:
        return (np.abs(ef[:, 0, 0]), np.zeros((nf, 0))) if scalings else np.abs(ef[:, 0, 0])
    bad = ~np.isfinite(ef).all(axis=(1, 2))
    ef[bad] = 0.0
    # start at the better of no scaling and the Perron scaling of |E|
    w, v = np.linalg.eig(np.abs(ef) + 1e-300)
    pv = np.abs(np.real(np.take_along_axis(v, np.argmax(np.real(w), axis=1)[:, None, None], axis=2)[:, :, 0]))
    pv = pv + 1e-12
    x_perron = np.log(pv[:, :1] / pv[:, 1:])
    x = np.zeros((nf, n - 1))
    s0 = _batched(ef, x)[0]
    s1 = _batched(ef, x_perron)[0]
    x = np.where((s1 < s0)[:, None], x_perron, x)
    sigma, grad, _, _ = _batched(ef, x)
    step = np.full(nf, 0.5)
    for _ in range(400):
        active = (np.abs(grad).max(axis=1) > 1e-10 * sigma) & (step > 1e-12) & (sigma > 0)
        if not active.any():
            break
        # a scaling may run off to infinity where an interaction path is missing (mu is
        # then approached, not reached): the clip keeps it finite
        trial = np.clip(x - (step / np.where(sigma > 0, sigma, 1.0))[:, None] * grad, -_LOG_D_MAX, _LOG_D_MAX)
        s_new, g_new, _, _ = _batched(ef, trial)
        better = active & (s_new < sigma)
        x[better], sigma[better], grad[better] = trial[better], s_new[better], g_new[better]
        step = np.where(better, step * 1.5, np.where(active, step * 0.5, step))
    sigma[bad] = np.nan
    return (sigma, x) if scalings else sigma


def _polished_upper(e: np.ndarray, logd: np.ndarray) -> float:
    """sigma_max(D E D^-1) minimised by Nelder-Mead from ``logd``. The gradient descent
    stops at a kink, where the top singular value is repeated and no single gradient
    points down; a search by values alone goes on along it. Any D gives an upper bound."""
    if not np.all(np.isfinite(logd)) or not np.all(np.isfinite(e)):
        return float("inf")
    def value(x: np.ndarray) -> float:
        if np.abs(x).max(initial=0.0) > _LOG_D_MAX:
            return float("inf")     # beyond any useful scaling (and the SVD's range)
        try:
            return _sigma(e, x)
        except np.linalg.LinAlgError:
            return float("inf")

    res = scipy.optimize.minimize(value, logd, method="Nelder-Mead",
                                  options={"xatol": 1e-10, "fatol": 1e-14, "maxiter": 400 * e.shape[0]})
    return float(min(res.fun, value(logd)))


def mu_lower_at(e: np.ndarray, upper: np.ndarray, at: np.ndarray | None = None,
                scalings: np.ndarray | None = None) -> np.ndarray:
    """The lower bound of mu at the indices ``at`` (all when None), NaN elsewhere.

    With the upper bound's optimal ``scalings`` the search starts from the phases the
    top singular vectors suggest: for ``M = D E D^-1`` with ``M v = sigma u`` and
    ``|u_i| = |v_i|`` (the optimum), ``U = diag(v_i/u_i)`` gives ``M U u = sigma u``, so
    ``rho(U E) >= sigma``: the bounds meet. Where the searches' tolerances put the lower
    bound above ``upper``, ``upper`` is raised to it (in place); where it stays below, the
    upper bound is searched again without its gradient (_polished_upper), and lowered."""
    ef = np.moveaxis(e, -1, 0)
    lower = np.full(ef.shape[0], np.nan)
    for k in (range(ef.shape[0]) if at is None else sorted(set(int(i) for i in at))):
        start = None
        if scalings is not None and ef.shape[1] > 1 and np.isfinite(ef[k]).all():
            _, _, u, v = _batched(ef[k][None], scalings[k][None])
            ratio = v[0] / np.where(np.abs(u[0]) > 0, u[0], 1.0)
            start = np.angle(ratio[1:] / ratio[0]) if abs(ratio[0]) > 0 else None
        if start is not None and _rho(ef[k], start) >= upper[k] * (1 - 1e-9):
            lower[k] = _rho(ef[k], start)          # the bounds meet: mu is known
        else:
            lower[k], _ = mu_lower(ef[k], start)
            if scalings is not None and lower[k] < upper[k] * (1 - 1e-6):
                upper[k] = min(upper[k], _polished_upper(ef[k], scalings[k]))
        if upper[k] < lower[k]:
            upper[k] = lower[k]
    return lower
