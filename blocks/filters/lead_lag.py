"""FILTERS::LeadLag: one lead-lag filter per element."""
from __future__ import annotations

import numpy as np

from deployer.core import Property, component

from . import checks
from .discretise import Prototype, lead_lag
from .lti_filter import LtiFilter


@component("FILTERS::LeadLag")
class LeadLag(LtiFilter):
    """Lead-lag per element, H = (s/wz + 1)/(s/wp + 1), prewarped at sqrt(wz wp).

    With the zero below the pole it is a lead (phase advance peaking at sqrt(wz wp)),
    with the zero above the pole a lag.
    """

    zero_frequency = Property("array", [], "zero frequency per element", unit="Hz")
    pole_frequency = Property("array", [], "pole frequency per element", unit="Hz")

    def prototype(self, n: int, ts: float) -> tuple[Prototype, dict[str, np.ndarray]]:
        fz = checks.frequencies(self, "zero_frequency", n, ts)
        fp = checks.frequencies(self, "pole_frequency", n, ts)
        return lead_lag(fz, fp), {"zero_frequency": fz, "pole_frequency": fp}
