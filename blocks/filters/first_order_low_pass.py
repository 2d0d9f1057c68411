"""FILTERS::FirstOrderLowPass: one first-order low-pass per element (not in the TU/e library)."""
from __future__ import annotations

import numpy as np

from deployer.core import component

from . import checks
from .discretise import Prototype, low_pass_1
from .lti_filter import LtiFilter


@component("FILTERS::FirstOrderLowPass")
class FirstOrderLowPass(LtiFilter):
    """First-order low-pass per element, H = 1/(s/w + 1), prewarped at the pole.

    Bad data (every filter bank, LtiFilter): sizes by the library's rule (missing elements
    read as 0, extra ones are ignored, said once); a NaN or inf element writes NaN and
    its filter keeps its state (said once).
    """

    pole_frequency = checks.frequencies("pole (cut-off) frequency per element")

    def prototype(self, n: int, ts: float) -> tuple[Prototype, dict[str, np.ndarray]]:
        return low_pass_1(self.pole_frequency), {"pole_frequency": self.pole_frequency}
