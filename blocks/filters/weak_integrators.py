"""FILTERS::WeakIntegrators: one weak (PI-type) integrator per element."""
from __future__ import annotations

import numpy as np

from deployer.core import Property, component

from . import checks
from .discretise import Prototype, weak_integrator
from .lti_filter import LtiFilter


@component("FILTERS::WeakIntegrators")
class WeakIntegrators(LtiFilter):
    """Weak integrator per element, H = (s + wz)/s: integral action below wz, gain 1 above.

    Prewarped at the zero.
    """

    zero_frequency = Property("array", [], "zero frequency per element (integral action "
                              "below it)", unit="Hz")

    def prototype(self, n: int, ts: float) -> tuple[Prototype, dict[str, np.ndarray]]:
        fz = checks.frequencies(self, "zero_frequency", n, ts)
        return weak_integrator(fz), {"zero_frequency": fz}
