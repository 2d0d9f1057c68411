"""SOURCES::SineWave: a sine per element."""
from __future__ import annotations

import logging

import numpy as np

from deployer.core import Output, Property, TaskContext, component

from blocks.math._support import size_error

log = logging.getLogger("deployer")


@component("SOURCES::SineWave")
class SineWave(TaskContext):
    """``out = amplitude sin(2 pi frequency t + phase) + bias`` per element, with ``t`` the
    engine-clock time since start (``k Ts`` of the real component)."""

    vector_size = Property("int", 1, "number of elements")
    frequency = Property("array", [], "frequency per element, >= 0", unit="Hz")
    amplitude = Property("array", [], "amplitude per element", unit="unit of out")
    phase = Property("array", [], "phase per element", unit="rad")
    bias = Property("array", [], "offset per element", unit="unit of out")

    out = Output("doubles", size="vector_size", doc="the sines")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.t_start = 0.0

    def configure_hook(self) -> bool:
        self.require(self.vector_size >= 1,
                     f"{self.name}: property vector_size must be at least 1, got {self.vector_size}")
        return True

    def start_hook(self) -> bool:
        n = self.vector_size
        for prop in ("frequency", "amplitude", "phase", "bias"):
            value = getattr(self, prop)
            self.require(len(value) == n, size_error(self, prop, value, n, "vector_size"))
            self.require(bool(np.all(np.isfinite(value))),
                         f"{self.name}: property {prop} must be finite, got {value.tolist()}")
        self.require(bool(np.all(self.frequency >= 0)),
                     f"{self.name}: property frequency must be >= 0, got {self.frequency.tolist()}")
        period = self.period()
        if period > 0 and np.any(self.frequency > 0.5 / period):
            log.warning("%s: property frequency %s is above the Nyquist frequency %g Hz of its "
                        "%g s period: the output aliases", self.name, self.frequency.tolist(),
                        0.5 / period, period)
        self.t_start = self.time()
        return True

    def update_hook(self) -> None:
        n = self.vector_size
        if not len(self.frequency) == len(self.amplitude) == len(self.phase) == len(self.bias) == n:
            self.report_once("sizes", "frequency/amplitude/phase/bias no longer have "
                             f"vector_size ({n}) entries: output held", logging.ERROR)
            return
        t = self.time() - self.t_start
        self.out.write(self.amplitude * np.sin(2.0 * np.pi * self.frequency * t + self.phase) + self.bias)
