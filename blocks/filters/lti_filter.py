"""LtiFilter: the common body of the linear filter banks (one SISO filter per element)."""
from __future__ import annotations

import math

import numpy as np

from deployer.core import Input, Output, Property
from deployer.core.kernel import Kernel, KernelComponent
from deployer.core.samples import conform, report_nonfinite

from . import checks
from .discretise import Discrete, Prototype, tdf2_element, tustin


class LtiFilter(KernelComponent):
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
    The maths is a compiled step (docs/writing-components.md, "A compiled step").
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
        self.coefficients = np.array([0.0, 1.0, 1.0])
        self._z = np.zeros(0)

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
        order = self.b.shape[1] - 1
        self.coefficients = np.concatenate([[float(order)], self.b.ravel(), self.a.ravel()])
        return True

    def start_hook(self) -> bool:
        self.reset()
        return True

    # the order, then b and a row by row; the state: each element's m delays in turn
    kernel = Kernel(params=("coefficients",), state=("z",))

    @staticmethod
    def step_kernel(p, x, flow, u, out):  # type: ignore[no-untyped-def]
        """One sample of every element's transposed-direct-form-II filter: the operations
        of discretise.tdf2_step in its order (``b1 x - a1 y + z1``), so its bits. An
        element that is not finite writes NaN and keeps its state (status 1)."""
        if flow[0] != 2:
            flow[1] = 0
            return 0
        n, m = out.size, int(p[0])
        w = m + 1
        bad = 0
        for i in range(n):
            xi = u[i]
            if not math.isfinite(xi):
                out[i] = math.nan
                bad = 1
                continue
            out[i] = tdf2_element(p, 1 + i * w, 1 + (n + i) * w, x, i * m, m, xi)
        return bad

    def on_status(self, code: int) -> None:
        xs = conform(self, "in", self.in_.last, self.vector_size).tolist()
        report_nonfinite(self, "in", xs, "that element writes NaN and its filter keeps its state")

    @property
    def z(self) -> np.ndarray:
        """The filters' state, element by element (the step's state)."""
        return self._z

    @z.setter
    def z(self, value: np.ndarray) -> None:
        self._z = np.asarray(value, dtype=float)

    def reset(self) -> None:
        """Zero every element's state (as at start)."""
        self._z = np.zeros(self.vector_size * (self.b.shape[1] - 1))

    def state(self) -> np.ndarray:
        """The state as an array of shape (n, m), as ``discretise.tdf2_step`` keeps it."""
        return self._z.reshape(self.vector_size, self.b.shape[1] - 1).copy()
