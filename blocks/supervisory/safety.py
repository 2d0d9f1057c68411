"""SUPERVISORY::Safety: the latched hardware enable, tripped by joint errors and saturation."""
from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np

from deployer.core import Input, NewData, NoData, Output, Property, TaskContext, component
from deployer.core.samples import REFUSE, conform

from .checks import STALE_PERIODS, BoolChecks, StaleWatch

log = logging.getLogger("deployer")

#: A joint error above its maximum trips on the sample that makes it MORE than this
#: many consecutive samples (the 4th).
MAX_CONSECUTIVE_ERRORS = 3



@component("SUPERVISORY::Safety")
class Safety(TaskContext):
    """Enable the hardware while the loop is safe; once tripped, stay disabled until restarted.

    Evaluated on every update, reading only new samples (an old sample counts once):

    - joint error ``i`` exceeding ``maxJointErrors[i]`` (strictly) on more than 3
      consecutive ``jointErrors`` samples trips, on the 4th; a sample within bounds
      restarts the count;
    - effort ``i`` with ``|u| >= motorSaturations[i]`` on every ``controlEffort``
      sample from time ``t0`` on trips at the first such sample at which
      ``t - t0 >= maxConSatTime`` (engine clock); an unsaturated sample ends the run;
    - an additional safety is armed by its first new ``true`` after start; a new
      ``false`` on an armed one trips (before that, ``false`` means "not ready yet",
      e.g. the torso encoders not initialised, and holds ``enable`` false untripped);
    - a NaN or infinite entry among the checked ones trips at once, and so does a vector
      with fewer than ``Nj``/``Nm`` elements; the elements after the first ``Nj``/``Nm``
      are not checked (RTT's sizes are data: core/samples.py), which is reported once;
    - stale inputs trip: an input that has shown a steady period (three consecutive
      intervals within a factor 1.5, the first interval after a start not counted) and
      then delivers nothing for more than ``stale_periods`` of its period trips. A chain
      upstream that falls silent (a component that stopped writing, a bus that stopped)
      would otherwise leave ``enable`` true and the motors on their last command. The
      Safety wakes itself up for this check (``wake_after``) when its triggering input
      stops. A flag written only when it changes never shows a period, and is never stale.

    Tripped is latched: ``enable`` false and ``error`` true every update until the next
    start, which clears the latch, the counts and the arming. Untripped, ``enable`` is
    true once jointErrors and controlEffort have shown a steady period (so a chain that
    delivered once and stopped never enables) and every additional safety is armed;
    ``error`` is false. Stop writes ``enable`` false. In RunTimeError it checks on.
    """

    # The enable loop (Safety -> Controller.enable -> Controller.jointErrors -> Safety)
    # closes through a polled port, which the engine reads a tick late: the Safety itself
    # runs in the same tick as the effort it checks, so a trip reaches the boards at once.

    Nj = Property("int", 0, "number of joints (size of jointErrors)", aliases=("NJ",), min=0,
                  structural=True)
    Nm = Property("int", 0, "number of motors (size of controlEffort)", aliases=("NM",), min=0,
                  structural=True)
    maxJointErrors = Property("array", [], "largest allowed |joint error|, Nj entries",
                              unit="joint units (m, rad, m/s, ...)", size="Nj", min=0.0)
    motorSaturations = Property("array", [], "|control effort| at or above which a motor counts "
                                "as saturated, Nm entries", unit="effort units (bits, V, Nm)",
                                size="Nm", min=0.0)
    maxConSatTime = Property("double", 0.0, "longest allowed continuous saturation", unit="s", min=0.0)
    additional_safeties = Property("strings", [], "names of extra std_msgs/Bool inputs made at "
                                   "configure: each must say true before enable; false after that trips",
                                   structural=True)
    stale_periods = Property("int", STALE_PERIODS, "an input silent for more than this many of its "
                             "expected periods trips (the thesis saw 4 frames lost in a row)", min=1)

    jointErrors = Input("doubles", size="Nj", doc="joint errors, Nj values")
    controlEffort = Input("doubles", event=True, size="Nm", doc="control efforts, Nm values (triggers)")
    enable = Output("bool", doc="true while safe: the hardware and controller enable")
    # not ``error``: that attribute is TaskCore's error() transition
    error_out = Output("bool", name="error", doc="true once tripped, until the next start")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.checks = BoolChecks(self, "additional safety: true arms it, false after that trips")
        self.stale = StaleWatch(self)
        self._clear()

    # -- lifecycle ---------------------------------------------------------------------
    def configure_hook(self) -> bool:
        self.check_properties()  # the real scripts set every limit before configure
        self.checks.make(self.additional_safeties, "additional_safeties")
        return True

    def start_hook(self) -> bool:
        if self.Nj > 0:
            self.require(self.jointErrors.connected(),
                         f"{self.name}: input jointErrors is not connected (Nj is {self.Nj})")
        if self.Nm > 0:
            self.require(self.controlEffort.connected(),
                         f"{self.name}: input controlEffort is not connected (Nm is {self.Nm})")
        self.checks.require_connected("additional safety")
        self._clear()
        return True

    def stop_hook(self) -> None:
        self.enable.write(False)
        self.error_out.write(self.tripped)

    def cleanup_hook(self) -> None:
        self.checks.ports = []   # the core removes the inputs configure made

    def _clear(self) -> None:
        #: True once tripped, until the next start.
        self.tripped = False
        #: Why it tripped (for logs and the console).
        self.trip_reason = ""
        self.checks.clear()
        self.stale.clear()
        self._counts = np.zeros(max(self.Nj, 0), dtype=int)
        self._sat_since: list[float | None] = [None] * max(self.Nm, 0)

    # -- run time ----------------------------------------------------------------------
    def update_hook(self) -> None:
        now = self.time()
        failed = self.checks.read(now, self.stale)
        if failed is not None:
            self._trip(f"additional safety {failed} delivered false")
        ready = self.checks.all_armed
        if self.Nj > 0:
            status, e = self.jointErrors.read()
            if status == NewData:
                self.stale.arrived("jointErrors", now)
                self._check_joint_errors(e)
            ready = ready and self.stale.periodic("jointErrors")
        if self.Nm > 0:
            status, u = self.controlEffort.read()
            if status == NewData:
                self.stale.arrived("controlEffort", now)
                self._check_efforts(u, now)
            ready = ready and self.stale.periodic("controlEffort")
        if not self.tripped:
            stale = self.stale.problem(now, self.stale_periods)
            if stale:
                self._trip(stale)
        self.enable.write(ready and not self.tripped)
        self.error_out.write(self.tripped)

    def error_hook(self) -> None:
        # a Safety put in RunTimeError (its error() operation) keeps checking: it must
        # never leave the hardware enabled unchecked
        self.update_hook()

    def _vector(self, x: Any, size: int, port: str, prop: str) -> np.ndarray | None:
        v = conform(self, port, x, size, short=REFUSE)
        if v is None:
            got = np.asarray(x).size if isinstance(x, (list, tuple, np.ndarray)) else 0
            self._trip(f"{port} delivered {got} values, fewer than {prop} = {size}")
            return None
        if not all(map(math.isfinite, v.tolist())):  # all_finite, knowing v is 1-D float
            self._trip(f"{port} delivered non-finite values {v.tolist()}")
            return None
        return v

    def _check_joint_errors(self, x: Any) -> None:
        e = self._vector(x, self.Nj, "jointErrors", "Nj")
        if e is None:
            return
        # on floats: numpy costs microseconds a call on three entries; the array is only
        # rebuilt when a count changes
        old = self._counts.tolist()
        counts = [c + 1 if abs(v) > m else 0
                  for v, m, c in zip(e.tolist(), self.maxJointErrors.tolist(), old)]
        if counts != old:
            self._counts = np.array(counts, dtype=int)
        for i, c in enumerate(counts):
            if c > MAX_CONSECUTIVE_ERRORS:
                self._trip(f"joint error {i + 1} is {e[i]:g}, above {self.maxJointErrors[i]:g} for "
                           f"{c} consecutive samples")

    def _check_efforts(self, x: Any, now: float) -> None:
        u = self._vector(x, self.Nm, "controlEffort", "Nm")
        if u is None:
            return
        # floats instead of numpy scalars (indexing an array costs as much as the test)
        us = u.tolist()
        sats = self.motorSaturations.tolist()
        for i in range(self.Nm):
            if abs(us[i]) >= sats[i]:
                t0 = self._sat_since[i]
                if t0 is None:
                    t0 = self._sat_since[i] = now
                if now - t0 >= self.maxConSatTime - 1e-9:
                    self._trip(f"control effort {i + 1} is {us[i]:g}, saturated (>= "
                               f"{sats[i]:g}) for {now - t0:g} s")
            else:
                self._sat_since[i] = None

    def _trip(self, reason: str) -> None:
        if not self.tripped:
            self.tripped = True
            self.trip_reason = reason
            log.error("%s: t=%.4f s: safety tripped: %s; disabled until restarted",
                      self.name, self.time(), reason)
