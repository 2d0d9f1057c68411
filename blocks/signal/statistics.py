"""Signal::Statistics: running figures of merit of a vector signal, readable as properties."""
from __future__ import annotations

import math

import numpy as np

from deployer.core import Input, NewData, Property, TaskContext, component, operation
from deployer.core.types import all_finite


@component("Signal::Statistics")
class Statistics(TaskContext):
    """Accumulate, per element, the 2-norm over samples, the RMS, the mean and the
    largest magnitude of ``in`` (thesis eq. 2.16: ``||e||_2 = sqrt(sum_k e_k^2)``).

    The figures are properties, so a script prints them after ``waitForInterrupt()``.
    Samples taken before ``skip_time`` (the start transient) are ignored; NaN samples are
    counted in ``nan_count`` and left out of the figures.
    """

    vector_size = Property("int", 1, "number of elements")
    skip_time = Property("double", 0.0, "ignore samples before this time", unit="s")
    count = Property("int", 0, "samples accumulated")
    nan_count = Property("int", 0, "samples with a NaN or infinite element")
    norm2 = Property("array", [], "2-norm over samples, per element")
    rms = Property("array", [], "root mean square, per element")
    mean = Property("array", [], "mean, per element")
    maximum = Property("array", [], "largest magnitude, per element")

    inp = Input("doubles", name="in", event=True, size="vector_size")

    def configure_hook(self) -> bool:
        self.require(self.vector_size > 0, f"{self.name}: vector_size must be positive, got {self.vector_size}")
        self.reset()
        return True

    @operation
    def reset(self) -> bool:
        """Forget every accumulated sample."""
        n = self.vector_size
        self._sumsq, self._sum = np.zeros(n), np.zeros(n)
        self.count = self.nan_count = 0
        self.norm2, self.rms, self.mean, self.maximum = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        return True

    def update_hook(self) -> None:
        status, x = self.inp.read()
        if status != NewData or self.time() < self.skip_time - 1e-12:
            return
        x = np.asarray(x, dtype=float)
        if x.shape != (self.vector_size,) or not all_finite(x):
            self.nan_count += 1
            return
        self.count += 1
        self._sumsq = self._sumsq + x * x
        self._sum = self._sum + x
        self.norm2 = np.sqrt(self._sumsq)
        self.rms = self.norm2 / math.sqrt(self.count)
        self.mean = self._sum / self.count
        self.maximum = np.maximum(self.maximum, np.abs(x))
