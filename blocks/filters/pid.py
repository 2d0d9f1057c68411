"""FILTERS::PID: a PID controller with a filtered derivative per element (not in the TU/e library)."""
from __future__ import annotations

from deployer.core import Property, component

from . import checks
from .discretise import Discrete, pid
from .lti_filter import LtiFilter


def _gains(doc: str, unit: str) -> Property:
    """A design property of ``vector_size`` finite gains; structural: configure designs from it."""
    return Property("array", [], doc, unit=unit, size="vector_size", structural=True)


@component("FILTERS::PID")
class PID(LtiFilter):
    """PID per element on the error at ``in``, H = kp + ki/s + kd s/(s/wd + 1).

    Tustin: the integral by the trapezoidal rule (exact ramp slope ki), the filtered
    derivative prewarped at its pole wd; one second-order filter per element. A filter
    at Nyquist may become a pass-through; a controller may not (gain 1, no integral
    action), so the derivative pole must lie strictly below Nyquist. A bad input
    element writes NaN (an invalid effort, on which the safety downstream trips) and
    keeps that element's state.
    """

    kp = _gains("proportional gain per element", "out/in")
    ki = _gains("integral gain per element", "out/(in s)")
    kd = _gains("derivative gain per element", "out s/in")
    derivative_pole_frequency = checks.frequencies("pole of the derivative's low-pass filter per "
                                                   "element (below Nyquist)",
                                                   check=checks.below_nyquist)

    def design(self, n: int, ts: float) -> Discrete:
        return pid(self.kp, self.ki, self.kd, self.derivative_pole_frequency, ts)
