"""SOURCES::SineWave: a sine per element."""
from __future__ import annotations

import logging

import numpy as np

from deployer.core import Output, Property, TaskContext, component

log = logging.getLogger("deployer")


@component("SOURCES::SineWave")
class SineWave(TaskContext):
    """``out = amplitude sin(2 pi frequency t + phase) + bias`` per element, with ``t`` the
    engine-clock time since start (``k Ts`` of the real component).

    Start fails unless the four arrays have ``vector_size`` finite entries and every
    frequency is >= 0 (above the Nyquist frequency of the period: a warning at start); a
    write while running takes effect at the next period, and a bad one is refused.
    """

    vector_size = Property("int", 1, "number of elements", min=1, structural=True)
    frequency = Property("array", [], "frequency per element, >= 0", unit="Hz", size="vector_size",
                         min=0.0)
    amplitude = Property("array", [], "amplitude per element", unit="unit of out", size="vector_size")
    phase = Property("array", [], "phase per element", unit="rad", size="vector_size")
    bias = Property("array", [], "offset per element", unit="unit of out", size="vector_size")

    out = Output("doubles", size="vector_size", doc="the sines")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.t_start = 0.0

    def start_hook(self) -> bool:
        period = self.period()
        if period > 0 and np.any(self.frequency > 0.5 / period):
            log.warning("%s: property frequency %s is above the Nyquist frequency %g Hz of its "
                        "%g s period: the output aliases", self.name, self.frequency.tolist(),
                        0.5 / period, period)
        self.t_start = self.time()
        return True

    def update_hook(self) -> None:
        t = self.time() - self.t_start
        self.out.write(self.amplitude * np.sin(2.0 * np.pi * self.frequency * t + self.phase) + self.bias)
