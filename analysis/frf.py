"""Frequency response functions by the three-point method (thesis 2.3.1).

White noise ``d`` is added at the plant input under closed-loop control; the plant
input ``u`` (d included) and the error ``e = r - y`` are logged with it. Per excited
input ``j`` (one run each), Welch's averaged spectra give the columns

    S[:, j]  = Phi_{d_j u} / Phi_{d_j d_j}     sensitivity  (I + C P)^-1,   d -> u
    PS[:, j] = Phi_{d_j e} / Phi_{d_j d_j}     process sensitivity  -P (I + C P)^-1,  d -> e

(MATLAB's ``tfestimate``, the H1 estimator) and the plant follows as
``P = -PS S^-1`` (eq. 2.11), frequency by frequency. Matrices are complex arrays of
shape ``(rows, columns, frequencies)``, the layout of the JSON file.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import scipy.signal

from .errors import AnalysisError

#: Fewest Welch averages the default resolution aims at.
MIN_AVERAGES = 8


@dataclass
class Spectral:
    """How the spectra were estimated: Hann window of ``nperseg`` samples, 50 % overlap."""
    fs: float
    nperseg: int
    averages: int

    @property
    def resolution(self) -> float:
        """Frequency resolution [Hz]: fs / nperseg."""
        return self.fs / self.nperseg

    def describe(self) -> str:
        """One line for reports."""
        return (f"resolution {self.resolution:.4g} Hz (Hann window of {self.nperseg} samples at "
                f"{self.fs:g} Hz, 50 % overlap, {self.averages} averages)")


@dataclass
class FRF:
    """A measured (or computed) MIMO frequency response.

    ``P``, ``S``, ``PS``: complex, shape (rows, columns, len(f)); ``coherence``: the
    coherence of each ``PS`` element (d_j -> e_i, what limits P), ``coherence_S`` that of
    each ``S`` element (d_j -> u_i); both real, NaN when unknown (a computed FRF).
    """
    f: np.ndarray
    P: np.ndarray
    S: np.ndarray | None = None
    PS: np.ndarray | None = None
    coherence: np.ndarray | None = None
    coherence_S: np.ndarray | None = None
    spectral: Spectral | None = None
    inputs: list[str] = field(default_factory=list)
    outputs: list[str] = field(default_factory=list)
    plant_inputs: list[str] = field(default_factory=list)
    files: list[str] = field(default_factory=list)

    def to_control(self, which: str = "P") -> Any:
        """``P`` (or ``S``, ``PS``) as a python-control ``FrequencyResponseData``.

        Our frequencies are in Hz; python-control's are in rad/s: the result's ``omega``
        is ``2 pi f``. Its shape is (outputs, inputs, frequencies), as ours."""
        import control
        data = getattr(self, which)
        if data is None:
            raise AnalysisError(f"this FRF has no {which}")
        return control.FrequencyResponseData(np.asarray(data), 2 * np.pi * np.asarray(self.f, dtype=float))

    @property
    def shape(self) -> tuple[int, int]:
        """(outputs, inputs) of the plant."""
        return self.P.shape[0], self.P.shape[1]

    def min_coherence(self) -> np.ndarray:
        """Per frequency, the lowest coherence of the diagonal of S and PS (NaN if unknown)."""
        if self.coherence is None:
            return np.full(self.f.size, np.nan)
        n = min(self.shape)
        parts = [self.coherence[i, i] for i in range(n)]
        if self.coherence_S is not None:
            parts += [self.coherence_S[i, i] for i in range(min(self.coherence_S.shape[:2]))]
        return np.min(parts, axis=0)

    def band(self, fmin: float | None = None, fmax: float | None = None) -> "FRF":
        """The part of the FRF with fmin <= f <= fmax."""
        keep = np.ones(self.f.size, dtype=bool)
        if fmin is not None:
            keep &= self.f >= fmin
        if fmax is not None:
            keep &= self.f <= fmax
        if not keep.any():
            raise AnalysisError(f"no FRF frequencies between {fmin} and {fmax} Hz "
                                f"(the FRF covers {self.f[0]:g} to {self.f[-1]:g} Hz)")

        def cut(x: np.ndarray | None) -> np.ndarray | None:
            return None if x is None else x[..., keep]
        return FRF(self.f[keep], self.P[..., keep], cut(self.S), cut(self.PS), cut(self.coherence),
                   cut(self.coherence_S), self.spectral, self.inputs, self.outputs,
                   self.plant_inputs, self.files)

    # -- JSON ------------------------------------------------------------------------
    def to_json(self) -> dict[str, Any]:
        """The FRF as JSON data: ``f`` [Hz]; ``P``, ``S``, ``PS`` as [row][col][freq] of
        [re, im]; ``coherence`` (of PS) and ``coherence_S`` as [row][col][freq] of reals;
        plus how it was measured."""
        out: dict[str, Any] = {"f": self.f.tolist(), "P": _complex_list(self.P)}
        for key in ("S", "PS"):
            value = getattr(self, key)
            if value is not None:
                out[key] = _complex_list(value)
        if self.coherence is not None:
            out["coherence"] = _real_list(self.coherence)
        if self.coherence_S is not None:
            out["coherence_S"] = _real_list(self.coherence_S)
        if self.spectral is not None:
            out["fs"] = self.spectral.fs
            out["resolution"] = self.spectral.resolution
            out["nperseg"] = self.spectral.nperseg
            out["averages"] = self.spectral.averages
        out["d"] = self.inputs
        out["u"] = self.plant_inputs
        out["e"] = self.outputs
        out["files"] = self.files
        return out

    def save(self, path: str | Path) -> None:
        """Write the JSON file."""
        try:
            Path(path).write_text(json.dumps(self.to_json()), encoding="utf-8")
        except OSError as exc:
            raise AnalysisError(f"{path}: cannot write: {exc.strerror or exc}") from None

    @classmethod
    def from_json(cls, data: dict[str, Any], where: str = "FRF") -> "FRF":
        """Read the JSON data written by ``to_json`` (``f`` and ``P`` are required)."""
        if not isinstance(data, dict) or "f" not in data or "P" not in data:
            raise AnalysisError(f"{where}: not an FRF file (needs at least 'f' and 'P')")
        f = _array(data["f"], f"{where}: f", 1).astype(float)
        p = _complex_array(data["P"], f"{where}: P", f.size)
        parts = {k: _complex_array(data[k], f"{where}: {k}", f.size) if k in data else None
                 for k in ("S", "PS")}
        coh = {k: _array(data[k], f"{where}: {k}", 3).astype(float) if k in data else None
               for k in ("coherence", "coherence_S")}
        spectral = None
        if "fs" in data and "nperseg" in data:
            spectral = Spectral(float(data["fs"]), int(data["nperseg"]), int(data.get("averages", 0)))
        return cls(f, p, parts["S"], parts["PS"], coh["coherence"], coh["coherence_S"], spectral,
                   list(data.get("d", [])), list(data.get("e", [])), list(data.get("u", [])),
                   list(data.get("files", [])))

    @classmethod
    def load(cls, path: str | Path) -> "FRF":
        """Read an FRF JSON file."""
        try:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
        except OSError as exc:
            raise AnalysisError(f"{path}: cannot read: {exc.strerror or exc}") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise AnalysisError(f"{path}: not a JSON file ({exc})") from None
        return cls.from_json(data, str(path))


def _complex_list(x: np.ndarray) -> list:
    return np.stack([x.real, x.imag], axis=-1).tolist()


def _real_list(x: np.ndarray) -> list:
    return np.where(np.isfinite(x), x, np.nan).tolist()


def _array(value: Any, where: str, ndim: int) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise AnalysisError(f"{where}: not a (nested) list of numbers") from None
    if arr.ndim != ndim:
        raise AnalysisError(f"{where}: expected {ndim} levels of lists, got {arr.ndim}")
    return arr


def _complex_array(value: Any, where: str, nf: int) -> np.ndarray:
    arr = _array(value, where, 4)
    if arr.shape[-1] != 2:
        raise AnalysisError(f"{where}: each value must be [re, im]")
    if arr.shape[2] != nf:
        raise AnalysisError(f"{where}: {arr.shape[2]} frequencies, f has {nf}")
    return arr[..., 0] + 1j * arr[..., 1]


# -- estimation ------------------------------------------------------------------------
def default_nperseg(n_samples: int) -> int:
    """The largest power of two giving at least MIN_AVERAGES Welch averages (50 % overlap)
    on ``n_samples``, at least 16."""
    limit = 2 * n_samples / (MIN_AVERAGES + 1)
    k = max(4, int(math.floor(math.log2(max(limit, 16)))))
    return 1 << k


def spectral_setup(n_samples: int, fs: float, resolution: float | None) -> Spectral:
    """Choose the Welch segment for the shortest run: from ``resolution`` [Hz] if given."""
    if resolution is None:
        nperseg = default_nperseg(n_samples)
    else:
        if not (math.isfinite(resolution) and resolution > 0):
            raise AnalysisError(f"--resolution must be a positive frequency in Hz, got {resolution}")
        nperseg = int(round(fs / resolution))
        if nperseg < 8:
            raise AnalysisError(f"--resolution {resolution} Hz is too coarse for fs = {fs:g} Hz "
                                f"(fewer than 8 samples per segment)")
    if nperseg > n_samples:
        raise AnalysisError(f"a resolution of {fs / nperseg:.4g} Hz needs segments of {nperseg} "
                            f"samples, the shortest trace has {n_samples} ({n_samples / fs:.3g} s): "
                            f"measure longer or ask for a coarser --resolution")
    averages = max(1, (n_samples - nperseg) // (nperseg // 2) + 1)
    return Spectral(fs, nperseg, averages)


def _welch(x: np.ndarray, y: np.ndarray, sp: Spectral) -> tuple[np.ndarray, np.ndarray]:
    f, pxy = scipy.signal.csd(x, y, fs=sp.fs, window="hann", nperseg=sp.nperseg,
                              noverlap=sp.nperseg // 2, detrend="constant")
    return f, pxy


def three_point(runs: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]], sp: Spectral,
                inputs: Sequence[str] = (), plant_inputs: Sequence[str] = (),
                outputs: Sequence[str] = (), files: Sequence[str] = ()) -> FRF:
    """The three-point FRF from one run per excited input.

    ``runs[j] = (d_j, u, e)``: the excited disturbance (samples,), the plant inputs
    (n_u, samples) and the errors (n_e, samples) of run j. Needs as many runs as plant
    inputs (S must be square to give P). DC is left out (the mean is removed per segment).
    """
    n_d = len(runs)
    n_u = runs[0][1].shape[0]
    n_e = runs[0][2].shape[0]
    if n_u != n_d:
        raise AnalysisError(f"{n_d} excited input(s) but {n_u} plant input column(s) (--u): "
                            "P = -PS S^-1 needs one run per plant input")
    cols_s, cols_ps, coh_s, coh_ps = [], [], [], []
    f = None
    for j, (d, u, e) in enumerate(runs):
        if u.shape[0] != n_u or e.shape[0] != n_e:
            raise AnalysisError(f"run {j + 1} has {u.shape[0]} u and {e.shape[0]} e columns, "
                                f"run 1 has {n_u} and {n_e}")
        d = d - d.mean()
        if not np.any(d):
            name = inputs[j] if j < len(inputs) else f"d{j + 1}"
            where = f" in {files[j]}" if j < len(files) else ""
            raise AnalysisError(f"the disturbance {name}{where} is constant: that run excites "
                                "nothing (is the noise on the right input?)")
        f, pdd = scipy.signal.welch(d, fs=sp.fs, window="hann", nperseg=sp.nperseg,
                                    noverlap=sp.nperseg // 2, detrend="constant")
        s_col, ps_col, cs, cps = [], [], [], []
        for sig, col, coh in ((u, s_col, cs), (e, ps_col, cps)):
            for x in sig:
                _, pdx = _welch(d, x, sp)
                _, pxx = scipy.signal.welch(x, fs=sp.fs, window="hann", nperseg=sp.nperseg,
                                            noverlap=sp.nperseg // 2, detrend="constant")
                col.append(pdx / pdd)
                with np.errstate(divide="ignore", invalid="ignore"):
                    coh.append(np.abs(pdx) ** 2 / (pdd * pxx))
        cols_s.append(s_col)
        cols_ps.append(ps_col)
        coh_s.append(cs)
        coh_ps.append(cps)
    keep = slice(1, None)          # no DC
    s = np.transpose(np.array(cols_s), (1, 0, 2))[..., keep]
    ps = np.transpose(np.array(cols_ps), (1, 0, 2))[..., keep]
    c_s = np.transpose(np.array(coh_s), (1, 0, 2))[..., keep]
    c_ps = np.transpose(np.array(coh_ps), (1, 0, 2))[..., keep]
    p = plant_from_sensitivities(s, ps)
    return FRF(f[keep], p, s, ps, np.clip(c_ps, 0.0, 1.0), np.clip(c_s, 0.0, 1.0), sp,
               list(inputs), list(outputs), list(plant_inputs), list(files))


def plant_from_sensitivities(s: np.ndarray, ps: np.ndarray) -> np.ndarray:
    """P = -PS S^-1 per frequency (eq. 2.11); S (n, n, nf), PS (m, n, nf) -> P (m, n, nf).
    A singular S gives NaN at that frequency."""
    s_f = np.moveaxis(s, -1, 0)
    ps_f = np.moveaxis(ps, -1, 0)
    out = np.full(ps_f.shape, np.nan + 0j)
    for k in range(s_f.shape[0]):
        try:
            # P S = -PS  <=>  S^T P^T = -PS^T
            out[k] = -np.linalg.solve(s_f[k].T, ps_f[k].T).T
        except np.linalg.LinAlgError:
            pass
    return np.moveaxis(out, 0, -1)


def from_response(f: np.ndarray, p: np.ndarray) -> FRF:
    """An FRF object for a computed response ``p`` (rows, cols, len(f)) or (len(f),)."""
    p = np.asarray(p, dtype=complex)
    if p.ndim == 1:
        p = p[None, None, :]
    return FRF(np.asarray(f, dtype=float), p)
