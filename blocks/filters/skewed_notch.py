"""FILTERS::SkewedNotch: one (skewed) notch per element."""
from __future__ import annotations

import numpy as np

from deployer.core import component

from . import checks
from .discretise import Prototype, skewed_notch
from .lti_filter import LtiFilter


@component("FILTERS::SkewedNotch")
class SkewedNotch(LtiFilter):
    """Skewed notch per element, H = ((s/wz)^2 + 2 dz s/wz + 1)/((s/wp)^2 + 2 dp s/wp + 1).

    Prewarped at sqrt(wz wp): the notch frequency itself when wz == wp. Gain 1 at DC
    and (wp/wz)^2 at high frequency. A zero pole damping is accepted with a warning.

    Bad data (every filter bank, LtiFilter): sizes by the library's rule (missing elements
    read as 0, extra ones are ignored, said once); a NaN or inf element writes NaN and
    its filter keeps its state (said once).
    """

    zero_frequency = checks.frequencies("zero (notch) frequency per element")
    zero_damping = checks.dampings("relative damping of the zeros per element "
                                   "(0: infinitely deep notch)")
    pole_frequency = checks.frequencies("pole frequency per element")
    pole_damping = checks.dampings("relative damping of the poles per element")

    def prototype(self, n: int, ts: float) -> tuple[Prototype, dict[str, np.ndarray]]:
        checks.warn_undamped(self, "pole_damping", self.pole_damping)
        fz, fp = self.zero_frequency, self.pole_frequency
        return (skewed_notch(fz, self.zero_damping, fp, self.pole_damping),
                {"zero_frequency": fz, "pole_frequency": fp})
