"""FILTERS::PID: a PID controller with a filtered derivative per element (not in the TU/e library)."""
from __future__ import annotations

import numpy as np

from deployer.core import Property, component

from . import checks
from .discretise import Discrete, at_nyquist, nyquist, pid
from .lti_filter import LtiFilter


@component("FILTERS::PID")
class PID(LtiFilter):
    """PID per element on the error at ``in``, H = kp + ki/s + kd s/(s/wd + 1).

    Tustin: the integral by the trapezoidal rule (exact ramp slope ki), the filtered
    derivative prewarped at its pole wd; one second-order filter per element. Its
    output is a control effort, so a bad input gives 0 on that element.
    """

    kp = Property("array", [], "proportional gain per element", unit="out/in")
    ki = Property("array", [], "integral gain per element", unit="out/(in s)")
    kd = Property("array", [], "derivative gain per element", unit="out s/in")
    derivative_pole_frequency = Property("array", [], "pole of the derivative's low-pass "
                                         "filter per element (below Nyquist)", unit="Hz")

    bad_output = 0.0

    def design(self, n: int, ts: float) -> Discrete:
        kp = checks.sized(self, "kp", n)
        ki = checks.sized(self, "ki", n)
        kd = checks.sized(self, "kd", n)
        fd = checks.frequencies(self, "derivative_pole_frequency", n, ts)
        # a filter at Nyquist may become a pass-through; a controller may not (gain 1,
        # no integral action), so the derivative pole must lie strictly below Nyquist
        for i in np.flatnonzero(at_nyquist(fd, ts)):
            self.require(False, f"{self.name}: property derivative_pole_frequency[{i}] = "
                                f"{fd[i]:g} Hz is at Nyquist ({nyquist(ts):g} Hz at "
                                f"sampling_time {ts:g} s): a PID needs it below Nyquist")
        return pid(kp, ki, kd, fd, ts)
