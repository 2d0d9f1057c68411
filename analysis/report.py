"""Plain-text tables of the numbers, for the terminal and for reports."""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .frf import FRF
from .loops import Margins, MimoCheck


def good_ranges(f: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    """Contiguous frequency ranges where ``mask`` holds, longest (in decades) first."""
    out = []
    k = 0
    n = len(f)
    while k < n:
        if not mask[k]:
            k += 1
            continue
        j = k
        while j + 1 < n and mask[j + 1]:
            j += 1
        out.append((float(f[k]), float(f[j])))
        k = j + 1
    return sorted(out, key=lambda r: -(math.log10(r[1]) - math.log10(r[0])) if r[0] > 0 else 0)


def ranges_text(f: np.ndarray, mask: np.ndarray, limit: int = 3) -> str:
    """The (up to ``limit``) longest ranges where ``mask`` holds, in frequency order."""
    r = [x for x in good_ranges(f, mask) if x[1] > x[0]][:limit]
    if not r:
        return "none"
    return ", ".join(f"{lo:.3g}-{hi:.3g} Hz" for lo, hi in sorted(r))


def _num(x: float, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if math.isinf(x):
        return "inf"
    return f"{x:.{digits}g}"


def table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """Columns aligned, the first left, the others right."""
    cols = [header, *rows]
    widths = [max(len(r[i]) for r in cols) for i in range(len(header))]
    lines = []
    for r in cols:
        cells = [r[0].ljust(widths[0])] + [c.rjust(w) for c, w in zip(r[1:], widths[1:])]
        lines.append("  ".join(cells).rstrip())
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def log_points(f: np.ndarray, per_decade: int = 5) -> np.ndarray:
    """Indices of ``f`` near log-spaced frequencies (for tables)."""
    lo, hi = math.log10(max(f[0], 1e-9)), math.log10(f[-1])
    wanted = 10 ** np.arange(math.floor(lo * per_decade) / per_decade, hi + 1e-9, 1 / per_decade)
    idx = sorted({int(np.argmin(np.abs(f - w))) for w in wanted if f[0] <= w <= f[-1] * 1.0001})
    return np.array(idx, dtype=int)


def frf_summary(frf: FRF, threshold: float = 0.9) -> str:
    """What was measured, how well, and the diagonal of P at log-spaced frequencies."""
    n, m = frf.shape
    lines = [f"FRF by the three-point method from {max(1, len(frf.files))} run(s): "
             f"{n} x {m} plant P = -PS S^-1"]
    if frf.spectral is not None:
        lines.append(f"  {frf.spectral.describe()}")
    if frf.inputs:
        lines.append(f"  d: {', '.join(frf.inputs)}")
        lines.append(f"  u: {', '.join(frf.plant_inputs)}")
        lines.append(f"  e: {', '.join(frf.outputs)}")
    if frf.coherence is not None:
        lines.append(f"  where the coherence exceeds {threshold} (of PS, and of S on the diagonal):")
        for i in range(n):
            for j in range(m):
                mask = frf.coherence[i, j] > threshold
                if i == j and frf.coherence_S is not None:
                    mask &= frf.coherence_S[i, j] > threshold
                lines.append(f"    P[{i + 1},{j + 1}]: {ranges_text(frf.f, mask)}")
    header = ["f [Hz]"]
    k = min(n, m)
    for i in range(k):
        header += [f"|P{i + 1}{i + 1}| [dB]", "arg [deg]"]
        if frf.coherence is not None:
            header += ["coh PS", "coh S"]
    rows = []
    phases = [np.degrees(np.unwrap(np.angle(frf.P[i, i]))) for i in range(k)]
    for idx in log_points(frf.f):
        row = [f"{frf.f[idx]:.3g}"]
        for i in range(k):
            row += [f"{20 * math.log10(abs(frf.P[i, i, idx])):.1f}" if abs(frf.P[i, i, idx]) > 0 else "-",
                    f"{phases[i][idx]:.0f}"]
            if frf.coherence is not None:
                cs = frf.coherence_S[i, i, idx] if frf.coherence_S is not None else math.nan
                row += [f"{frf.coherence[i, i, idx]:.2f}", _num(cs, 2)]
        rows.append(row)
    lines.append("")
    lines.append(table(header, rows))
    return "\n".join(lines)


def margins_table(names: Sequence[str], settings: dict[str, np.ndarray], elements: Sequence[int],
                  margins: Sequence[Margins]) -> str:
    """The controller settings and loop numbers per direction, as thesis table 2.1."""
    units = {"gains": "", "zero_freq_WeakIntegrator": " [Hz]", "zero_freq_LeadLag": " [Hz]",
             "pole_freq_LeadLag": " [Hz]", "zero_freq_Notch": " [Hz]", "zero_damp_Notch": " [-]",
             "pole_freq_Notch": " [Hz]", "pole_damp_Notch": " [-]", "pole_freq_LowPass": " [Hz]",
             "pole_damp_LowPass": " [-]"}
    rows = []
    for prop, values in settings.items():
        rows.append([prop + units.get(prop, ""), *[_num(float(values[e]), 4) for e in elements]])
    rows.append(["bandwidth (0 dB crossover) [Hz]", *[_num(m.bandwidth) for m in margins]])
    rows.append(["modulus margin max|S| [dB]", *[_num(m.modulus_margin_db) for m in margins]])
    rows.append(["  at [Hz]", *[_num(m.modulus_margin_at) for m in margins]])
    rows.append(["phase margin [deg]", *[_num(m.phase_margin) for m in margins]])
    rows.append(["gain margin [dB]", *[_num(m.gain_margin_db) for m in margins]])
    rows.append(["  at [Hz]", *[_num(m.gain_margin_at) for m in margins]])
    rows.append(["0 dB crossovers [Hz]", *["/".join(f"{c:.3g}" for c in m.crossovers) or "none"
                                          for m in margins]])
    return table(["direction", *names], rows)


def mimo_text(check: MimoCheck) -> str:
    """Eq. 2.17 in one paragraph."""
    worst, at = check.worst()
    rel = (check.mu_upper - check.mu_lower) / np.maximum(check.mu_upper, 1e-300)
    gap = float(np.nanmax(rel)) if np.isfinite(rel).any() else float("nan")
    verdict = "holds: the decentralised loops are stable together" if check.satisfied() else \
        "does NOT hold over the whole band (a sufficient condition: not a proof of instability)"
    return (f"MIMO criterion sigma_max(T~) < 1/mu(E_T) (thesis eq. 2.17), {check.f[0]:.3g}-{check.f[-1]:.3g} Hz: "
            f"{verdict}.\n  largest sigma_max(T~) mu(E_T) = {worst:.3g} at {at:.3g} Hz; "
            f"the lower and upper bounds of mu differ by at most {100 * gap:.2g} % "
            f"(where the lower one was computed).")


def rga_table(f: np.ndarray, curves: Sequence[tuple[str, np.ndarray]],
              at: Sequence[float] | None = None) -> str:
    """The RGA numbers at chosen (default: log-spaced) frequencies."""
    if at:
        idx = sorted({int(np.argmin(np.abs(f - a))) for a in at})
    else:
        idx = list(log_points(f, 4))
    rows = [[f"{f[k]:.3g}", *[_num(float(r[k])) for _, r in curves]] for k in idx]
    return table(["f [Hz]", *[f"RGA number, {label}" for label, _ in curves]], rows)
