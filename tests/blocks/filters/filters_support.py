"""Independent references for the filter tests: scipy's discretisation and responses."""
from __future__ import annotations

import logging

import numpy as np
from scipy import signal

TS = 1e-3


def prewarped(num: list[float], den: list[float], f_hz: float, ts: float = TS) -> tuple[np.ndarray, np.ndarray]:
    """scipy's bilinear transform, prewarped so it is exact at ``f_hz``."""
    w = 2 * np.pi * f_hz
    b, a = signal.bilinear(num, den, fs=w / (2 * np.tan(w * ts / 2)))
    return b, a


def discrete_at(b: np.ndarray, a: np.ndarray, f_hz: float, ts: float = TS) -> complex:
    """H(e^{j w ts}) at ``f_hz``."""
    return signal.freqz(b, a, worN=[2 * np.pi * f_hz * ts])[1][0]


def continuous_at(num: list[float], den: list[float], f_hz: float) -> complex:
    """H(j w) at ``f_hz``."""
    return signal.freqs(num, den, worN=[2 * np.pi * f_hz])[1][0]


def drive(h, xs: np.ndarray, port: str = "in", out: str = "out") -> np.ndarray:
    """Feed each row of ``xs`` to ``port`` for one tick; return the rows written to ``out``."""
    ys = []
    for x in xs:
        h.feed(port, np.array(x, dtype=float))
        h.step()
        ys.append(np.array(h.output(out)))
    return np.array(ys)


def warnings_of(caplog) -> list[str]:
    """The messages logged at WARNING or above by the deployer logger."""
    return [r.getMessage() for r in caplog.records
            if r.name == "deployer" and r.levelno >= logging.WARNING]
