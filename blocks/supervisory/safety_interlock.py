"""SUPERVISORY::SafetyInterlock: extra checks that cut into a configured Safety's input."""
from __future__ import annotations

import logging

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.samples import REFUSE, conform

from .checks import STALE_PERIODS, BoolChecks, StaleWatch

log = logging.getLogger("deployer")


@component("SUPERVISORY::SafetyInterlock")
class SafetyInterlock(TaskContext):
    """Pass a signal into a Safety unchanged while extra checks hold; once one fails, send
    NaN instead, on which that Safety trips at once.

    A robot's own scripts fix their Safety's inputs at its configure, and its enable,
    the boards it drives and the supervisor's part error are wired already: a script
    deployed after them cannot add a check to that Safety. It can re-route one of the
    Safety's inputs through this component (``Safety.jointErrors.disconnect()``, then
    the Safety's source into ``in`` and ``out`` into the Safety), so that the robot's
    own Safety makes the hardware safe, latches, reports the part's error and waits for
    the operator's restart, exactly as it does for its own limits.

    Each update, on new data on ``in`` or on a check: the checks (``checks``, one
    std_msgs/Bool event input each, made at configure) are read as the Safety's additional safeties are (armed by
    a first true, a false after that fails); an input silent for more than
    ``stale_periods`` of its expected periods fails too, and so does a check that has not
    said true within ``stale_periods`` of ``in``'s periods after ``in`` began (its source
    is not running) and an ``in`` with fewer than ``vector_size`` elements (as strict as
    the Safety it feeds). While nothing failed, ``out`` is the first ``vector_size``
    elements of ``in``; after a failure,
    latched until the next start, ``out`` is NaN and ``tripped`` true, and the failure is
    logged once with its reason. Register it as an enabled peer of the part, so the
    restart that restarts the Safety restarts it too.
    """

    vector_size = Property("int", 1, "number of elements passed through", min=1, structural=True)
    checks = Property("strings", [], "names of the std_msgs/Bool inputs made at configure: each "
                      "must say true to arm, a false after that cuts", structural=True)
    stale_periods = Property("int", STALE_PERIODS, "an input silent for more than this many of its "
                             "expected periods cuts", min=1)

    in_ = Input("doubles", name="in", event=True, size="vector_size",
                doc="the signal the Safety checks (e.g. its filtered joint errors)")
    out = Output("doubles", size="vector_size", doc="in while every check holds, NaN once one failed")
    tripped_out = Output("bool", name="tripped", doc="true once a check failed, until the next start")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        # event ports: a check that fails cuts at once, even if ``in`` stopped
        self.inputs = BoolChecks(self, "check: true arms it, false after that cuts the signal", event=True)
        self.stale = StaleWatch(self)
        self.tripped = False
        self.trip_reason = ""
        self._in_since: float | None = None   # the first ``in`` since start

    def configure_hook(self) -> bool:
        self.inputs.make(self.checks, "checks")
        return True

    def start_hook(self) -> bool:
        self.require(self.in_.connected(), f"{self.name}: input in is not connected")
        self.inputs.require_connected("check")
        self.inputs.clear()
        self.stale.clear()
        self.tripped = False
        self.trip_reason = ""
        self._in_since = None
        return True

    def cleanup_hook(self) -> None:
        self.inputs.ports = []   # the core removes the inputs configure made

    def update_hook(self) -> None:
        now = self.time()
        failed = self.inputs.read(now, self.stale)
        status, x = self.in_.read()
        y = None
        if status == NewData:
            self.stale.arrived("in", now)
            if self._in_since is None:
                self._in_since = now
            # strict as the Safety it feeds: fewer elements than it passes cut, they must
            # not reach the Safety padded with zeros
            y = conform(self, "in", x, self.vector_size, short=REFUSE)
        if not self.tripped:
            reason = (f"check {failed} delivered false" if failed
                      else f"in delivered fewer than vector_size = {self.vector_size} values"
                      if status == NewData and y is None
                      else self._never_armed(now) or self.stale.problem(now, self.stale_periods))
            if reason:
                self.tripped = True
                self.trip_reason = reason
                targets = ", ".join(ch.input.full_name for ch in self.out.channels) or "nothing"
                log.error("%s: t=%.4f s: interlock tripped: %s; sending NaN to %s until restarted",
                          self.name, now, reason, targets)
        if status == NewData or self.tripped:
            self.out.write(np.full(self.vector_size, np.nan) if self.tripped else y)
        self.tripped_out.write(self.tripped)

    def _never_armed(self, now: float) -> str | None:
        """A check that has not said true within ``stale_periods`` of ``in``'s periods
        after ``in`` began: its source is not running (the Safety would not enable; the
        interlock cannot hold it disabled without cutting)."""
        if self.inputs.all_armed or self._in_since is None or not self.stale.periodic("in"):
            return None
        if now - self._in_since <= self.stale_periods * self.stale.period("in") + 1e-9:
            return None
        names = ", ".join(p.name for p in self.inputs.ports if p.name not in self.inputs.armed)
        return f"check {names} never said true since the start"
