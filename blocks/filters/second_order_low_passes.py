"""FILTERS::SecondOrderLowPasses: one second-order low-pass per element."""
from __future__ import annotations

import numpy as np

from deployer.core import Property, component

from . import checks
from .discretise import Prototype, low_pass_2
from .lti_filter import LtiFilter


@component("FILTERS::SecondOrderLowPasses")
class SecondOrderLowPasses(LtiFilter):
    """Second-order low-pass per element, H = 1/((s/w)^2 + 2 d s/w + 1), prewarped at the pole."""

    pole_frequency = Property("array", [], "pole frequency per element", unit="Hz")
    pole_damping = Property("array", [], "relative damping of the pole per element", unit="-")

    def prototype(self, n: int, ts: float) -> tuple[Prototype, dict[str, np.ndarray]]:
        f = checks.frequencies(self, "pole_frequency", n, ts)
        d = checks.dampings(self, "pole_damping", n, pole=True)
        return low_pass_2(f, d), {"pole_frequency": f}
