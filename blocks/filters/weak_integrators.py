"""FILTERS::WeakIntegrators: one weak (PI-type) integrator per element."""
from __future__ import annotations

import numpy as np

from deployer.core import component

from . import checks
from .discretise import Prototype, weak_integrator
from .lti_filter import LtiFilter


@component("FILTERS::WeakIntegrators")
class WeakIntegrators(LtiFilter):
    """Weak integrator per element, H = (s + wz)/s: integral action below wz, gain 1 above.

    Prewarped at the zero.

    Bad data (every filter bank, LtiFilter): sizes by the library's rule (missing elements
    read as 0, extra ones are ignored, said once); a NaN or inf element writes NaN and
    its filter keeps its state (said once).
    """

    zero_frequency = checks.frequencies("zero frequency per element (integral action below it)")

    def prototype(self, n: int, ts: float) -> tuple[Prototype, dict[str, np.ndarray]]:
        return weak_integrator(self.zero_frequency), {"zero_frequency": self.zero_frequency}
