"""Signal::Statistics: running figures of merit of a vector signal, readable as properties."""
from __future__ import annotations

import math

import numpy as np

from deployer.core import Input, NewData, Property, TaskContext, component, operation
from deployer.core.samples import conform


@component("Signal::Statistics")
class Statistics(TaskContext):
    """Accumulate, per element, the 2-norm over samples, the RMS, the mean and the
    largest magnitude of ``in`` (thesis eq. 2.16: ``||e||_2 = sqrt(sum_k e_k^2)``).

    The figures are properties, so a script prints them after ``waitForInterrupt()``.
    Samples taken before ``skip_time`` (the start transient) are ignored. A script may
    write ``maximum`` (``vector_size`` entries) while running: the largest magnitude goes
    on from that value; the other figures come from the component's own sums.

    Bad data: ``in`` follows the library's rule for sizes (missing elements read as 0,
    extra ones are ignored, reported once); a sample with a NaN or inf element, or one
    that is not a vector of numbers, is counted in ``nan_count`` and left out of the
    figures (a figure of merit of NaN would hide every good sample).
    """

    vector_size = Property("int", 1, "number of elements", min=1, structural=True)
    skip_time = Property("double", 0.0, "ignore samples before this time", unit="s", min=0.0)
    count = Property("int", 0, "samples accumulated", min=0)
    nan_count = Property("int", 0, "samples with a NaN or infinite element, or unreadable", min=0)
    # the figures: vector_size entries each (configure makes them), NaN allowed from outside
    norm2 = Property("array", [], "2-norm over samples, per element", size="vector_size", finite=False)
    rms = Property("array", [], "root mean square, per element", size="vector_size", finite=False)
    mean = Property("array", [], "mean, per element", size="vector_size", finite=False)
    maximum = Property("array", [], "largest magnitude, per element", size="vector_size", finite=False)

    inp = Input("doubles", name="in", event=True, size="vector_size")

    def configure_hook(self) -> bool:
        self.reset()
        return True

    @operation
    def reset(self) -> bool:
        """Forget every accumulated sample."""
        n = self.vector_size
        # the sums as lists of floats: numpy costs a microsecond a call on a few entries
        self._sumsq, self._sum = [0.0] * n, [0.0] * n
        self.count = self.nan_count = 0
        self.norm2, self.rms, self.mean, self.maximum = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        return True

    def update_hook(self) -> None:
        status, x = self.inp.read()
        if status != NewData or self.time() < self.skip_time - 1e-12:
            return
        xs = conform(self, "in", x, len(self._sum)).tolist()
        if not all(map(math.isfinite, xs)):
            self.nan_count += 1
            return
        self.count += 1
        # element by element in one loop, the same IEEE operations numpy does: s + v*v,
        # sqrt (math's equals numpy's), / sqrt(count), / count; np.maximum keeps its
        # first operand when it is larger or NaN, else the second (a tie gives the second)
        count, sqrt_count = self.count, math.sqrt(self.count)
        sumsq, total, norm2, rms, mean, maximum = [], [], [], [], [], []
        for q, t, v, mi in zip(self._sumsq, self._sum, xs, self.maximum.tolist()):
            q += v * v
            t += v
            r = math.sqrt(q)
            a = abs(v)
            sumsq.append(q)
            total.append(t)
            norm2.append(r)
            rms.append(r / sqrt_count)
            mean.append(t / count)
            maximum.append(mi if (mi > a or mi != mi) else a)
        self._sumsq, self._sum = sumsq, total
        self.norm2, self.rms, self.mean, self.maximum = (np.array(norm2), np.array(rms), np.array(mean),
                                                         np.array(maximum))
