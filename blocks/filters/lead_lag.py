"""FILTERS::LeadLag: one lead-lag filter per element."""
from __future__ import annotations

import numpy as np

from deployer.core import component

from . import checks
from .discretise import Prototype, lead_lag
from .lti_filter import LtiFilter


@component("FILTERS::LeadLag")
class LeadLag(LtiFilter):
    """Lead-lag per element, H = (s/wz + 1)/(s/wp + 1), prewarped at sqrt(wz wp).

    With the zero below the pole it is a lead (phase advance peaking at sqrt(wz wp)),
    with the zero above the pole a lag.

    Bad data (every filter bank, LtiFilter): sizes by the library's rule (missing elements
    read as 0, extra ones are ignored, said once); a NaN or inf element writes NaN and
    its filter keeps its state (said once).
    """

    zero_frequency = checks.frequencies("zero frequency per element")
    pole_frequency = checks.frequencies("pole frequency per element")

    def prototype(self, n: int, ts: float) -> tuple[Prototype, dict[str, np.ndarray]]:
        fz, fp = self.zero_frequency, self.pole_frequency
        return lead_lag(fz, fp), {"zero_frequency": fz, "pole_frequency": fp}
