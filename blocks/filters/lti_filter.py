"""LtiFilter: the common body of the linear filter banks (one SISO filter per element)."""
from __future__ import annotations

import math

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext
from deployer.core.samples import conform, report_nonfinite

from . import checks
from .discretise import Discrete, Prototype, Tdf2Bank, tustin


class LtiFilter(TaskContext):
    """A bank of ``vector_size`` discrete filters, designed from a continuous prototype.

    Subclasses declare their design properties (``checks.frequencies``, ``checks.dampings``:
    the core checks them before configure) and implement ``prototype()``: the continuous
    transfer functions plus the properties that set the prewarp frequency (named in the
    warning when it lands on Nyquist), or override ``design()``. Configure designs the
    filters (prewarped Tustin); start zeroes the state; each sample on ``in`` advances it.

    Bad data: ``in`` follows the library's rule for sizes (missing elements read as 0,
    extra ones are ignored, reported once); an element that receives NaN or inf writes
    NaN and its filter keeps its state (reported once), so a safety downstream (SERGIO
    filters the joint errors before the Safety) sees the fault and the filter recovers
    with the next good sample; an unreadable sample writes NaN on every element.
    """

    vector_size = Property("int", 1, "number of elements, one filter each", unit="-", min=1,
                           structural=True)
    sampling_time = Property("double", 0.001, "sampling time the filter is designed for "
                             "(the period of the chain that feeds it)", unit="s", positive=True,
                             structural=True)

    in_ = Input("doubles", name="in", event=True, size="vector_size", doc="signal to filter")
    out = Output("doubles", size="vector_size", doc="filtered signal (NaN where in is not finite)")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.b = np.ones((1, 1))
        self.a = np.ones((1, 1))
        # coefficients and state as floats: every sample steps them (tdf2_step's bits)
        self.bank = Tdf2Bank(self.b, self.a)

    def prototype(self, n: int, ts: float) -> tuple[Prototype, dict[str, np.ndarray]]:
        """The continuous filters and the properties behind their prewarp."""
        raise NotImplementedError

    def design(self, n: int, ts: float) -> Discrete:
        """The discrete filters: the prototype, prewarped Tustin, Nyquist warnings."""
        proto, prewarp_props = self.prototype(n, ts)
        disc = tustin(proto, ts)
        checks.warn_passthrough(self, disc, prewarp_props, ts)
        return disc

    def configure_hook(self) -> bool:
        disc = self.design(self.vector_size, self.sampling_time)
        self.b, self.a = disc.b, disc.a
        self.bank = Tdf2Bank(self.b, self.a)
        return True

    def start_hook(self) -> bool:
        self.reset()
        return True

    def update_hook(self) -> None:
        status, sample = self.in_.read()
        if status != NewData:
            return
        xs = conform(self, "in", sample, len(self.bank)).tolist()
        if all(map(math.isfinite, xs)):
            self.out.write(np.array(self.bank.step(xs)))
            return
        report_nonfinite(self, "in", xs, "that element writes NaN and its filter keeps its state")
        self.out.write(np.array(self.bank.step(xs, [math.isfinite(v) for v in xs])))

    def reset(self) -> None:
        """Zero every element's state (as at start)."""
        self.bank.reset()
