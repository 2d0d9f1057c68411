"""Figures as PNG files: Bode with coherence, FRF magnitude matrix, open loops, Nyquist,
RGA numbers and the MIMO criterion. matplotlib is the optional ``plot`` extra: it is
imported only here, when a figure is asked for."""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .errors import InputError


def pyplot():
    """matplotlib.pyplot on the Agg backend (no display on CI or over ssh); matplotlib is
    optional, so its absence is an InputError saying how to install it."""
    try:
        import matplotlib
    except ImportError:
        raise InputError("plots need matplotlib, which is not installed: "
                            "pip install 'sergio-deployer[plot]' (or pip install matplotlib)") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _db(x: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return 20 * np.log10(np.abs(x))


def _phase(x: np.ndarray) -> np.ndarray:
    return np.degrees(np.unwrap(np.angle(x)))


def _phase_limits(ax, curves: Sequence[np.ndarray], good: np.ndarray | None) -> None:
    """The phase axis on the trustworthy points (coherence), in steps of 90 deg: through
    the noise above the coherent band an unwrapped phase runs off to thousands of degrees."""
    values = []
    for c in curves:
        c = np.asarray(c)
        keep = np.isfinite(c) if good is None else np.isfinite(c) & good
        values.append(c[keep])
    values = np.concatenate(values) if values else np.array([])
    if values.size:
        lo = 90.0 * np.floor(values.min() / 90.0)
        hi = 90.0 * np.ceil(values.max() / 90.0)
        ax.set_ylim(lo - 10.0, hi + 10.0)
        step = 90.0 if hi - lo <= 720 else 180.0
        ax.set_yticks(np.arange(lo, hi + 1.0, step))


def _title(text: str, width: int = 72) -> str:
    import textwrap
    return "\n".join(textwrap.wrap(text, width)) or text


def _db_limits(ax, curves: Sequence[np.ndarray]) -> None:
    """Keep the magnitude axis on the data that matters: a zero of the response (e.g. a
    Tustin low-pass at Nyquist) would otherwise stretch it to -700 dB."""
    values = np.concatenate([np.asarray(c)[np.isfinite(c)] for c in curves]) if curves else np.array([])
    if values.size:
        top = float(np.max(values))
        bottom = max(float(np.percentile(values, 1)), top - 160.0)
        ax.set_ylim(bottom - 5.0, top + 5.0)


def save(fig, path: str | Path, dpi: int = 120) -> str:
    """Write ``fig`` as ``path`` and close it; an unwritable path is an InputError."""
    try:
        fig.savefig(path, dpi=dpi)
    except OSError as exc:
        raise InputError(f"{path}: cannot write the figure: {exc.strerror or exc}") from None
    finally:
        import matplotlib.pyplot as plt
        plt.close(fig)
    return str(path)


def sibling(path: str | Path, suffix: str) -> str:
    """``out.png`` -> ``out_<suffix>.png``: the name of a companion figure."""
    p = Path(path)
    ext = p.suffix or ".png"
    return str(p.with_name(f"{p.stem}_{suffix}{ext}"))


def _freq_axis(ax, f: np.ndarray) -> None:
    ax.set_xscale("log")
    ax.set_xlim(f[0], f[-1])
    ax.grid(True, which="both", alpha=0.3)


def bode(f: np.ndarray, curves: Sequence[tuple[str, np.ndarray]], path: str | Path, title: str,
         unit: str = "", coherence: Sequence[tuple[str, np.ndarray]] = (),
         models: Sequence[tuple[str, np.ndarray]] = ()) -> str:
    """Magnitude [dB], phase [deg] and (if given) coherence over frequency [Hz]; the phase
    axis is scaled to where every coherence exceeds 0.5."""
    plt = pyplot()
    rows = 3 if coherence else 2
    fig, axes = plt.subplots(rows, 1, sharex=True, figsize=(8, 2.6 * rows + 0.6),
                             gridspec_kw={"height_ratios": [2, 1.4, 1][:rows]})
    for label, h in curves:
        axes[0].plot(f, _db(h), label=label, lw=1.2)
        axes[1].plot(f, _phase(h), lw=1.2)
    for label, h in models:
        axes[0].plot(f, _db(h), "k--", lw=1.0, label=label)
        axes[1].plot(f, _phase(h), "k--", lw=1.0)
    _db_limits(axes[0], [_db(h) for _, h in [*curves, *models]])
    good = None
    if coherence:
        good = np.min([np.nan_to_num(c, nan=1.0) for _, c in coherence], axis=0) > 0.5
    _phase_limits(axes[1], [_phase(h) for _, h in [*curves, *models]], good)
    axes[0].set_ylabel(f"magnitude [dB{(' re 1 ' + unit) if unit else ''}]")
    axes[1].set_ylabel("phase [deg]")
    if len(curves) + len(models) > 1:
        axes[0].legend(fontsize=8, ncol=2)
    if coherence:
        for label, c in coherence:
            axes[2].plot(f, c, lw=1.0, label=label)
        axes[2].set_ylim(0, 1.05)
        axes[2].set_ylabel("coherence [-]")
        axes[2].legend(fontsize=8, ncol=2, loc="lower left")
    for ax in axes:
        _freq_axis(ax, f)
    axes[-1].set_xlabel("frequency [Hz]")
    axes[0].set_title(_title(title))
    fig.tight_layout()
    return save(fig, path)


def magnitude_matrix(f: np.ndarray, p: np.ndarray, path: str | Path, title: str,
                     unit: str = "", in_names: Sequence[str] = (), out_names: Sequence[str] = ()) -> str:
    """Every element's magnitude [dB], one panel per element (thesis figure A.1)."""
    plt = pyplot()
    n, m = p.shape[:2]
    fig, axes = plt.subplots(n, m, sharex=True, sharey=True, figsize=(2.6 * m + 1, 2.0 * n + 1),
                             squeeze=False)
    for i in range(n):
        for j in range(m):
            ax = axes[i, j]
            ax.plot(f, _db(p[i, j]), lw=0.9, color="C0" if i == j else "C1")
            _freq_axis(ax, f)
            if i == 0:
                ax.set_title(f"from {in_names[j] if j < len(in_names) else j + 1}", fontsize=8)
            if j == 0:
                ax.set_ylabel(f"to {out_names[i] if i < len(out_names) else i + 1}\n[dB]", fontsize=8)
            if i == n - 1:
                ax.set_xlabel("frequency [Hz]", fontsize=8)
            ax.tick_params(labelsize=7)
    _db_limits(axes[0, 0], [_db(p[i, j]) for i in range(n) for j in range(m)])
    fig.suptitle(_title(f"{title}{(' [dB re 1 ' + unit + ']') if unit else ''}", 90))
    fig.tight_layout()
    return save(fig, path)


def nyquist(loops: Sequence[tuple[str, np.ndarray]], path: str | Path, title: str,
            modulus_db: float = 6.0) -> str:
    """Nyquist curves of the open loops near -1, with the circle |S| = ``modulus_db``."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    radius = 10 ** (-modulus_db / 20)
    t = np.linspace(0, 2 * np.pi, 361)
    ax.plot(-1 + radius * np.cos(t), radius * np.sin(t), "k:", lw=1.0,
            label=f"|S| = {modulus_db:g} dB")
    for label, h in loops:
        ax.plot(h.real, h.imag, lw=1.2, label=label)
    ax.plot([-1], [0], "r+", ms=12, mew=2)
    ax.set_xlim(-3, 1)
    ax.set_ylim(-2.5, 1.5)
    ax.set_aspect("equal")
    ax.axhline(0, color="0.6", lw=0.5)
    ax.axvline(0, color="0.6", lw=0.5)
    ax.set_xlabel("real part of L [-]")
    ax.set_ylabel("imaginary part of L [-]")
    ax.set_title(_title(title, 60))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    return save(fig, path)


def rga_numbers(f: np.ndarray, curves: Sequence[tuple[str, np.ndarray]], path: str | Path,
                title: str, coherence: np.ndarray | None = None) -> str:
    """RGA number over frequency, one curve per space (thesis figure 2.9)."""
    plt = pyplot()
    rows = 2 if coherence is not None and np.isfinite(coherence).any() else 1
    fig, axes = plt.subplots(rows, 1, sharex=True, figsize=(8, 3.4 + 1.6 * (rows - 1)), squeeze=False,
                             gridspec_kw={"height_ratios": [2.2, 1][:rows]})
    ax = axes[0, 0]
    for label, r in curves:
        ax.plot(f, r, lw=1.2, label=label)
    ax.set_yscale("log")
    ax.set_ylabel("RGA number [-]")
    ax.set_title(_title(title))
    ax.legend(fontsize=8)
    _freq_axis(ax, f)
    if rows == 2:
        axes[1, 0].plot(f, coherence, lw=1.0, color="0.3")
        axes[1, 0].set_ylim(0, 1.05)
        axes[1, 0].set_ylabel("min. coherence [-]")
        _freq_axis(axes[1, 0], f)
    axes[-1, 0].set_xlabel("frequency [Hz]")
    fig.tight_layout()
    return save(fig, path)


def mimo_criterion(f: np.ndarray, sigma_t: np.ndarray, mu: np.ndarray, path: str | Path,
                   title: str) -> str:
    """sigma_max(T~) against 1/mu(E_T) in dB (thesis figure 2.13): stable where the first
    stays below the second at every frequency."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(f, _db(sigma_t), lw=1.2, label=r"$\bar\sigma(\tilde T)$")
    with np.errstate(divide="ignore"):
        ax.plot(f, _db(1.0 / mu), lw=1.2, label=r"$1/\mu(E_T)$")
        _db_limits(ax, [_db(sigma_t), _db(1.0 / mu)])
    ax.set_ylabel("magnitude [dB]")
    ax.set_xlabel("frequency [Hz]")
    ax.set_title(_title(title))
    ax.legend(fontsize=9)
    _freq_axis(ax, f)
    fig.tight_layout()
    return save(fig, path)
