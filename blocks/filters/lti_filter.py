"""LtiFilter: the common body of the linear filter banks (one SISO filter per element)."""
from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext

from . import checks
from .discretise import Discrete, Prototype, Tdf2Bank, tustin


class LtiFilter(TaskContext):
    """A bank of ``vector_size`` discrete filters, designed from a continuous prototype.

    Subclasses implement ``prototype()``: validate their properties and return the
    continuous transfer functions plus the properties that set the prewarp frequency
    (named in the warning when it lands on Nyquist), or override ``design()``.
    Configure designs the filters (prewarped Tustin); start zeroes the state; each
    sample on ``in`` advances it.
    """

    vector_size = Property("int", 1, "number of elements, one filter each", unit="-")
    sampling_time = Property("double", 0.001, "sampling time the filter is designed for "
                             "(the period of the chain that feeds it)", unit="s")

    in_ = Input("doubles", name="in", event=True, size="vector_size", doc="signal to filter")
    out = Output("doubles", size="vector_size", doc="filtered signal")

    #: What an element outputs for a bad sample (NaN, wrong size); its state holds. NaN,
    #: so a safety downstream (SERGIO filters the joint errors before the Safety) sees the
    #: fault instead of a made-up value.
    bad_output: ClassVar[float] = math.nan

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.b = np.ones((1, 1))
        self.a = np.ones((1, 1))
        # coefficients and state as floats: every sample steps them (tdf2_step's bits)
        self.bank = Tdf2Bank(self.b, self.a)
        self.guard = checks.InputGuard(self)

    def prototype(self, n: int, ts: float) -> tuple[Prototype, dict[str, np.ndarray]]:
        """The validated continuous filters and the properties behind their prewarp."""
        raise NotImplementedError

    def design(self, n: int, ts: float) -> Discrete:
        """The discrete filters: the prototype, prewarped Tustin, Nyquist warnings."""
        proto, prewarp_props = self.prototype(n, ts)
        disc = tustin(proto, ts)
        checks.warn_passthrough(self, disc, prewarp_props, ts)
        return disc

    def configure_hook(self) -> bool:
        n = checks.vector_size(self)
        ts = checks.sampling_time(self)
        disc = self.design(n, ts)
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
        n = len(self.bank)
        x = self.guard.vector("in", sample, n)
        if x is None:
            self.out.write(np.full(n, self.bad_output))
            return
        xs = x.tolist()
        if all(map(math.isfinite, xs)):
            self.out.write(np.array(self.bank.step(xs)))
            return
        ok = self.guard.finite("in", x)  # reports the first bad entry
        self.out.write(np.array(self.bank.step(xs, ok.tolist(), fill=self.bad_output)))

    def reset(self) -> None:
        """Zero every element's state (as at start)."""
        self.bank.reset()
