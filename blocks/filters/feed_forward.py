"""FILTERS::FeedForward: Coulomb, direction, viscous and acceleration feedforward."""
from __future__ import annotations

import math

import numpy as np

from deployer.core import Input, NewData, NoData, Output, Property, TaskContext, component

from . import checks


@component("FILTERS::FeedForward")
class FeedForward(TaskContext):
    """Feedforward effort per element from a reference velocity v and acceleration a.

    out = (v > 0: c + d, v < 0: -c + d, v = 0: 0) + viscous * v + acceleration * a,
    with c the Coulomb gain and d the direction gain. A bad element gives 0 (this is
    an effort added to a controller's); a missing acceleration counts as 0.
    """

    vector_size = Property("int", 1, "number of elements", unit="-")
    coulomb_gain = Property("array", [], "Coulomb friction per element", unit="effort")
    viscous_gain = Property("array", [], "viscous friction per element", unit="effort s/m")
    acceleration_gain = Property("array", [], "inertia per element", unit="effort s^2/m")
    direction_gain = Property("array", [], "direction-independent offset while moving, "
                              "per element", unit="effort")

    vel_in = Input("doubles", event=True, size="vector_size", doc="reference velocity")
    acc_in = Input("doubles", size="vector_size", doc="reference acceleration (0 if absent)")
    out = Output("doubles", size="vector_size", doc="feedforward effort")

    GAINS = ("coulomb_gain", "viscous_gain", "acceleration_gain", "direction_gain")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.gains: dict[str, np.ndarray] = {}
        self.rows: list[tuple[float, float, float, float]] = []
        self.guard = checks.InputGuard(self)

    def configure_hook(self) -> bool:
        n = checks.vector_size(self)
        self.gains = {g: checks.sized(self, g, n) for g in self.GAINS}
        # per element (coulomb, direction, viscous, acceleration) as floats, for update_hook
        self.rows = list(zip(*(self.gains[g].tolist() for g in
                               ("coulomb_gain", "direction_gain", "viscous_gain", "acceleration_gain"))))
        return True

    def update_hook(self) -> None:
        status, sample = self.vel_in.read()
        if status != NewData:
            return
        n = len(self.gains["coulomb_gain"])
        v = self.guard.vector("vel_in", sample, n)
        if v is None:
            self.out.write(np.zeros(n))
            return
        a = np.zeros(n)
        status, sample = self.acc_in.read()
        if status != NoData:
            a = self.guard.vector("acc_in", sample, n)
            if a is None:
                self.out.write(np.zeros(n))
                return
        vs, as_ = v.tolist(), a.tolist()
        for port, x, xs in (("vel_in", v, vs), ("acc_in", a, as_)):
            if not all(map(math.isfinite, xs)):
                self.guard.finite(port, x)  # reports the first bad entry
        # on floats: numpy's sign(v) * c + (v != 0) * d + viscous * v + acceleration * a,
        # the same operations in the same order (its bits), 0 where v or a is not finite
        y = [_sign(vi) * c + (1.0 if vi != 0 else 0.0) * d + visc * vi + acc * ai
             if math.isfinite(vi) and math.isfinite(ai) else 0.0
             for (c, d, visc, acc), vi, ai in zip(self.rows, vs, as_)]
        self.out.write(np.array(y))


def _sign(v: float) -> float:
    """``np.sign`` of one float: 1.0, -1.0, 0.0 for either zero, NaN for NaN."""
    return 1.0 if v > 0.0 else -1.0 if v < 0.0 else 0.0 if v == 0.0 else v
