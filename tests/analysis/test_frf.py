"""The three-point FRF: S, PS and P = -PS S^-1 from closed-loop data, against the known
loop; the JSON layout of the issue; the spectral settings and their messages."""
from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.signal

from analysis.errors import AnalysisError
from analysis.frf import FRF, default_nperseg, plant_from_sensitivities, spectral_setup, three_point
from analysis_helpers import closed_loop_runs

TS = 1e-3
# a discretised mass with damping (P) under a PD-like controller (C), both known exactly
P_NUM, P_DEN = scipy.signal.cont2discrete(([1.0], [0.01, 0.05, 0.0]), TS, method="zoh")[:2]
P_NUM = np.ravel(P_NUM)
C_NUM, C_DEN = scipy.signal.bilinear([0.05 * 4.0, 4.0], [1 / (2 * np.pi * 200), 1.0], fs=1 / TS)


def _resp(num, den, f):
    return scipy.signal.freqz(num, den, worN=f, fs=1 / TS)[1]


def test_siso_sensitivities_and_plant_match_the_known_loop():
    d, u, e = closed_loop_runs(P_NUM, P_DEN, C_NUM, C_DEN, 40000)
    sp = spectral_setup(d.size, 1000.0, 0.5)
    frf = three_point([(d, u[None], e[None])], sp, ["d"], ["u"], ["e"])
    p = _resp(P_NUM, P_DEN, frf.f)
    c = _resp(C_NUM, C_DEN, frf.f)
    s = 1 / (1 + p * c)
    # (below a few times the resolution the window's leakage biases any Welch estimate)
    band = (frf.f > 5) & (frf.f < 400)
    assert np.abs(frf.S[0, 0][band] / s[band] - 1).max() < 0.02
    assert np.abs(frf.PS[0, 0][band] / (-p * s)[band] - 1).max() < 0.03
    assert np.abs(frf.P[0, 0][band] / p[band] - 1).max() < 0.03
    # noise-free linear loop: coherence 1 where the estimate is not limited by leakage
    assert frf.coherence[0, 0][band].min() > 0.98
    assert frf.coherence_S[0, 0][band].min() > 0.98
    assert frf.spectral.resolution == pytest.approx(0.5)
    assert frf.f[0] == pytest.approx(0.5)          # no DC
    assert frf.f[-1] == pytest.approx(500.0)


def test_measurement_noise_lowers_the_coherence_not_the_estimate():
    d, u, e = closed_loop_runs(P_NUM, P_DEN, C_NUM, C_DEN, 40000, noise=2e-5)
    frf = three_point([(d, u[None], e[None])], spectral_setup(d.size, 1000.0, 4.0))
    p = _resp(P_NUM, P_DEN, frf.f)
    coh = frf.coherence[0, 0]
    assert coh[frf.f > 300].mean() < coh[(frf.f > 5) & (frf.f < 30)].mean()
    good = coh > 0.9
    assert good.sum() > 10
    assert np.abs(np.log(frf.P[0, 0][good] / p[good])).max() < 0.15


def test_mimo_plant_from_one_input_at_a_time():
    """Two decoupled loops mixed by a constant matrix: P = M diag(p1, p2), measured one
    excited input per run, recovered element by element (eq. 2.11)."""
    rng = np.random.default_rng(4)
    n = 30000
    mix = np.array([[1.0, 0.3], [-0.2, 0.8]])
    runs = []
    # closed loop u = d - C(P u) with C = k I: simulate in the frequency domain
    f = np.fft.rfftfreq(n, TS)
    with np.errstate(divide="ignore", invalid="ignore"):
        p_diag = _resp(P_NUM, P_DEN, f)
        c = _resp(C_NUM, C_DEN, f)
    p_diag[0] = 0.0          # the integrator at DC: the mean is removed anyway
    p_full = mix[:, :, None] * p_diag[None, None, :]
    for j in range(2):
        dj = np.zeros((2, n))
        dj[j] = rng.uniform(-1, 1, n)
        dfft = np.fft.rfft(dj, axis=1)
        ufft = np.empty_like(dfft)
        efft = np.empty_like(dfft)
        for k in range(f.size):
            pk = p_full[:, :, k]
            sk = np.linalg.inv(np.eye(2) + c[k] * pk)
            ufft[:, k] = sk @ dfft[:, k]
            efft[:, k] = -pk @ ufft[:, k]
        runs.append((dj[j], np.fft.irfft(ufft, n), np.fft.irfft(efft, n)))
    frf = three_point(runs, spectral_setup(n, 1000.0, 1.0), ["d1", "d2"])
    truth = mix[:, :, None] * _resp(P_NUM, P_DEN, frf.f)[None, None, :]
    band = (frf.f > 5) & (frf.f < 400)
    rel = np.abs(frf.P[..., band] - truth[..., band]) / np.abs(truth[..., band]).max(axis=(0, 1))
    assert rel.max() < 0.08                         # leakage near the loop's crossover
    assert rel[..., frf.f[band] > 20].max() < 0.02
    assert frf.P.shape == (2, 2, frf.f.size)


def test_plant_from_sensitivities_is_minus_ps_times_inverse_s():
    rng = np.random.default_rng(1)
    s = rng.standard_normal((3, 3, 5)) + 1j * rng.standard_normal((3, 3, 5))
    p = rng.standard_normal((2, 3, 5)) + 1j * rng.standard_normal((2, 3, 5))
    ps = -np.einsum("ijf,jkf->ikf", p, s)
    assert np.allclose(plant_from_sensitivities(s, ps), p)


def test_json_layout_is_the_issues_and_round_trips(tmp_path):
    d, u, e = closed_loop_runs(P_NUM, P_DEN, C_NUM, C_DEN, 8000)
    frf = three_point([(d, u[None], e[None])], spectral_setup(d.size, 1000.0, None), ["d"], ["u"], ["e"],
                      ["run.csv"])
    path = tmp_path / "frf.json"
    frf.save(path)
    data = json.loads(path.read_text())
    nf = len(data["f"])
    for key in ("P", "S", "PS"):
        assert np.array(data[key]).shape == (1, 1, nf, 2)        # [row][col][freq] of [re, im]
    assert np.array(data["coherence"]).shape == (1, 1, nf)       # real
    back = FRF.load(path)
    assert np.allclose(back.P, frf.P) and np.allclose(back.f, frf.f)
    assert np.allclose(back.coherence, frf.coherence)
    assert back.spectral.resolution == pytest.approx(frf.spectral.resolution)
    assert back.inputs == ["d"] and back.files == ["run.csv"]


def test_default_resolution_gives_at_least_eight_averages():
    for n in (100, 5000, 8000, 123456):
        sp = spectral_setup(n, 1000.0, None)
        assert sp.averages >= 8 or sp.nperseg == 16
        assert sp.nperseg & (sp.nperseg - 1) == 0
    assert default_nperseg(8000) == 1024


def test_spectral_errors_say_what_to_do():
    with pytest.raises(AnalysisError, match=r"needs segments of 10000 samples, the shortest trace has 2000"):
        spectral_setup(2000, 1000.0, 0.1)
    with pytest.raises(AnalysisError, match="too coarse"):
        spectral_setup(2000, 1000.0, 400.0)
    with pytest.raises(AnalysisError, match="positive"):
        spectral_setup(2000, 1000.0, -1.0)


def test_a_run_without_excitation_or_a_non_square_s_is_refused():
    d, u, e = closed_loop_runs(P_NUM, P_DEN, C_NUM, C_DEN, 4000)
    sp = spectral_setup(d.size, 1000.0, None)
    with pytest.raises(AnalysisError, match="constant: that run excites nothing"):
        three_point([(np.zeros_like(d), u[None], e[None])], sp, ["Noise.out[0]"], files=["a.csv"])
    with pytest.raises(AnalysisError, match="one run per plant input"):
        three_point([(d, np.stack([u, u]), e[None])], sp)


def test_corrupt_json_is_reported(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(AnalysisError, match="not a JSON file"):
        FRF.load(bad)
    bad.write_text(json.dumps({"f": [1, 2]}))
    with pytest.raises(AnalysisError, match="not an FRF file"):
        FRF.load(bad)
    bad.write_text(json.dumps({"f": [1, 2], "P": [[[[1, 0]]]]}))
    with pytest.raises(AnalysisError, match="1 frequencies, f has 2"):
        FRF.load(bad)
    with pytest.raises(AnalysisError, match="cannot read"):
        FRF.load(tmp_path / "missing.json")
