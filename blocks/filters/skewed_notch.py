"""FILTERS::SkewedNotch: one (skewed) notch per element."""
from __future__ import annotations

import numpy as np

from deployer.core import Property, component

from . import checks
from .discretise import Prototype, skewed_notch
from .lti_filter import LtiFilter


@component("FILTERS::SkewedNotch")
class SkewedNotch(LtiFilter):
    """Skewed notch per element, H = ((s/wz)^2 + 2 dz s/wz + 1)/((s/wp)^2 + 2 dp s/wp + 1).

    Prewarped at sqrt(wz wp): the notch frequency itself when wz == wp. Gain 1 at DC
    and (wp/wz)^2 at high frequency.
    """

    zero_frequency = Property("array", [], "zero (notch) frequency per element", unit="Hz")
    zero_damping = Property("array", [], "relative damping of the zeros per element "
                            "(0: infinitely deep notch)", unit="-")
    pole_frequency = Property("array", [], "pole frequency per element", unit="Hz")
    pole_damping = Property("array", [], "relative damping of the poles per element", unit="-")

    def prototype(self, n: int, ts: float) -> tuple[Prototype, dict[str, np.ndarray]]:
        fz = checks.frequencies(self, "zero_frequency", n, ts)
        dz = checks.dampings(self, "zero_damping", n)
        fp = checks.frequencies(self, "pole_frequency", n, ts)
        dp = checks.dampings(self, "pole_damping", n, pole=True)
        return skewed_notch(fz, dz, fp, dp), {"zero_frequency": fz, "pole_frequency": fp}
