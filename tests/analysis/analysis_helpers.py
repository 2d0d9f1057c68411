"""Helpers of the analysis tests: closed loops with known plants (fast, in numpy) and
deployer runs of the FRF scripts (slower)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import scipy.signal

ROOT = Path(__file__).resolve().parents[2]


def closed_loop_runs(p_num: list, p_den: list, c_num: list, c_den: list, n: int, seed: int = 0,
                     noise: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A SISO discrete loop (Ts = 1 ms) with white d at the plant input: u = C e + d,
    y = P u, e = -y (+ white measurement noise on e). Returns (d, u, e)."""
    rng = np.random.default_rng(seed)
    d = rng.uniform(-1.0, 1.0, n)
    # polynomials in z^-1 (lfilter's convention): products by convolution, sums aligned
    # at z^0 (np.polymul/np.polyadd would strip and align at the other end)
    pc_num = np.convolve(p_num, c_num)
    pc_den = np.convolve(p_den, c_den)
    size = max(pc_num.size, pc_den.size)
    char = np.pad(pc_den, (0, size - pc_den.size)) + np.pad(pc_num, (0, size - pc_num.size))
    # d -> u is S = 1/(1 + PC), d -> e is -P S
    s_num, s_den = pc_den, char
    ps_num, ps_den = -np.convolve(p_num, c_den), char
    u = scipy.signal.lfilter(s_num, s_den, d)
    e = scipy.signal.lfilter(ps_num, ps_den, d) + noise * rng.standard_normal(n)
    return d, u, e


def run_deployer(script: str, duration: float, trace: Path, env: dict[str, str],
                 sets: tuple[str, ...] = ()) -> Path:
    """Run a deployment script in a subprocess (its own interpreter: no state shared with
    the tests), writing its trace to ``trace``."""
    cmd = [sys.executable, "-m", "deployer.cli", str(ROOT / script), "--duration", str(duration),
           "--quiet", "--set", f"Log.filename={trace}", *[a for s in sets for a in ("--set", s)]]
    full_env = {**os.environ, **env}
    result = subprocess.run(cmd, cwd=trace.parent, env=full_env, capture_output=True, text=True,
                            timeout=900)
    assert result.returncode == 0, result.stderr[-2000:]
    assert trace.exists(), result.stdout[-2000:]
    return trace
