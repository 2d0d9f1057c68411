"""FILTERS::FeedForward: Coulomb, direction, viscous and acceleration feedforward."""
from __future__ import annotations

import math

import numpy as np

from deployer.core import Input, NewData, NoData, Output, Property, TaskContext, component
from deployer.core.samples import conform, report_nonfinite



def _gain(doc: str, unit: str) -> Property:
    """``vector_size`` finite gains, one per element."""
    return Property("array", [], doc, unit=unit, size="vector_size")


@component("FILTERS::FeedForward")
class FeedForward(TaskContext):
    """Feedforward effort per element from a reference velocity v and acceleration a.

    out = (v > 0: c + d, v < 0: -c + d, v = 0: 0) + viscous * v + acceleration * a,
    with c the Coulomb gain and d the direction gain. Start fails unless every gain has
    ``vector_size`` finite entries; the gains may be changed while running.

    Bad data: both inputs follow the library's rule for sizes (missing elements read as
    0, extra ones are ignored, reported once); an acceleration never written counts as 0.
    A NaN or inf velocity or acceleration makes that element's effort NaN or inf
    (reported once): an invalid effort, on which the safety downstream trips.
    """

    vector_size = Property("int", 1, "number of elements", unit="-", min=1, structural=True)
    coulomb_gain = _gain("Coulomb friction per element", "effort")
    viscous_gain = _gain("viscous friction per element", "effort s/m")
    acceleration_gain = _gain("inertia per element", "effort s^2/m")
    direction_gain = _gain("direction-independent offset while moving, per element", "effort")

    vel_in = Input("doubles", event=True, size="vector_size", doc="reference velocity")
    acc_in = Input("doubles", size="vector_size", doc="reference acceleration (0 if absent)")
    out = Output("doubles", size="vector_size", doc="feedforward effort (not finite where an input is not)")

    def update_hook(self) -> None:
        status, sample = self.vel_in.read()
        if status != NewData:
            return
        n = self.vector_size
        vs = conform(self, "vel_in", sample, n).tolist()
        status, sample = self.acc_in.read()
        as_ = [0.0] * n if status == NoData else conform(self, "acc_in", sample, n).tolist()
        for port, xs in (("vel_in", vs), ("acc_in", as_)):
            if not all(map(math.isfinite, xs)):
                report_nonfinite(self, port, xs, "that element's effort is NaN")
        # on floats: numpy's sign(v) * c + (v != 0) * d + viscous * v + acceleration * a,
        # the same operations in the same order (its bits); NaN where v or a is NaN
        y = [_sign(vi) * c + (1.0 if vi != 0 else 0.0) * d + visc * vi + acc * ai
             for c, d, visc, acc, vi, ai in zip(self.coulomb_gain.tolist(), self.direction_gain.tolist(),
                                               self.viscous_gain.tolist(), self.acceleration_gain.tolist(),
                                               vs, as_)]
        self.out.write(np.array(y))


def _sign(v: float) -> float:
    """``np.sign`` of one float: 1.0, -1.0, 0.0 for either zero, NaN for NaN."""
    return 1.0 if v > 0.0 else -1.0 if v < 0.0 else 0.0 if v == 0.0 else v
