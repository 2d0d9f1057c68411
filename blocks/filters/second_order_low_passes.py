"""FILTERS::SecondOrderLowPasses: one second-order low-pass per element."""
from __future__ import annotations

import numpy as np

from deployer.core import component

from . import checks
from .discretise import Prototype, low_pass_2
from .lti_filter import LtiFilter


@component("FILTERS::SecondOrderLowPasses")
class SecondOrderLowPasses(LtiFilter):
    """Second-order low-pass per element, H = 1/((s/w)^2 + 2 d s/w + 1), prewarped at the pole.

    A zero damping is accepted with a warning (the filter rings at its pole).

    Bad data (every filter bank, LtiFilter): sizes by the library's rule (missing elements
    read as 0, extra ones are ignored, said once); a NaN or inf element writes NaN and
    its filter keeps its state (said once).
    """

    pole_frequency = checks.frequencies("pole frequency per element")
    pole_damping = checks.dampings("relative damping of the pole per element")

    def prototype(self, n: int, ts: float) -> tuple[Prototype, dict[str, np.ndarray]]:
        checks.warn_undamped(self, "pole_damping", self.pole_damping)
        return low_pass_2(self.pole_frequency, self.pole_damping), {"pole_frequency": self.pole_frequency}
