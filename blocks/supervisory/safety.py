"""SUPERVISORY::Safety: the latched hardware enable, tripped by joint errors and saturation."""
from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np

from deployer.core import Input, NewData, NoData, Output, Property, TaskContext, component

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
    - a NaN or infinite entry, or a vector of the wrong size, trips at once.

    Tripped is latched: ``enable`` false and ``error`` true every update until the next
    start, which clears the latch, the counts and the arming. Untripped, ``enable`` is
    true once jointErrors and controlEffort have delivered a sample and every
    additional safety is armed; ``error`` is false. Stop writes ``enable`` false.
    """

    # The enable loop (Safety -> Controller.enable -> Controller.jointErrors -> Safety)
    # closes through a polled port, which the engine reads a tick late: the Safety itself
    # runs in the same tick as the effort it checks, so a trip reaches the boards at once.

    Nj = Property("int", 0, "number of joints (size of jointErrors)", aliases=("NJ",))
    Nm = Property("int", 0, "number of motors (size of controlEffort)", aliases=("NM",))
    maxJointErrors = Property("array", [], "largest allowed |joint error|, Nj entries",
                              unit="joint units (m, rad, m/s, ...)")
    motorSaturations = Property("array", [], "|control effort| at or above which a motor counts "
                                "as saturated, Nm entries", unit="effort units (bits, V, Nm)")
    maxConSatTime = Property("double", 0.0, "longest allowed continuous saturation", unit="s")
    additional_safeties = Property("strings", [], "names of extra std_msgs/Bool inputs made at "
                                   "configure: each must say true before enable; false after that trips")

    jointErrors = Input("doubles", size="Nj", doc="joint errors, Nj values")
    controlEffort = Input("doubles", event=True, size="Nm", doc="control efforts, Nm values (triggers)")
    enable = Output("bool", doc="true while safe: the hardware and controller enable")
    # not ``error``: that attribute is TaskCore's error() transition
    error_out = Output("bool", name="error", doc="true once tripped, until the next start")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._extra: list[Any] = []
        self._clear()

    # -- lifecycle ---------------------------------------------------------------------
    def configure_hook(self) -> bool:
        self._check_properties()
        for port in self._extra:
            self.remove_port(port.name)
        taken = set(self.ports)
        for name in self.additional_safeties:
            self.require(name not in taken,
                         f"{self.name}: property additional_safeties names '{name}', which is "
                         "already a port of this component (or listed twice)")
            taken.add(name)
        self._extra = [self.add_input(name, "std_msgs/Bool",
                                      doc="additional safety: true arms it, false after that trips")
                       for name in self.additional_safeties]
        return True

    def start_hook(self) -> bool:
        self._check_properties()
        if self.Nj > 0:
            self.require(self.jointErrors.connected(),
                         f"{self.name}: input jointErrors is not connected (Nj is {self.Nj})")
        if self.Nm > 0:
            self.require(self.controlEffort.connected(),
                         f"{self.name}: input controlEffort is not connected (Nm is {self.Nm})")
        for port in self._extra:
            self.require(port.connected(), f"{self.name}: additional safety input {port.name} "
                         "is not connected")
        self._clear()
        return True

    def stop_hook(self) -> None:
        self.enable.write(False)
        self.error_out.write(self.tripped)

    def cleanup_hook(self) -> None:
        for port in self._extra:
            self.remove_port(port.name)
        self._extra = []

    def _check_properties(self) -> None:
        self.require(self.Nj >= 0, f"{self.name}: property Nj must be >= 0, got {self.Nj}")
        self.require(self.Nm >= 0, f"{self.name}: property Nm must be >= 0, got {self.Nm}")
        for prop, n, size in (("maxJointErrors", "Nj", self.Nj), ("motorSaturations", "Nm", self.Nm)):
            value = getattr(self, prop)
            self.require(len(value) == size, f"{self.name}: property {prop} has {len(value)} "
                         f"entries, {n} is {size}")
            self.require(bool(np.all(np.isfinite(value)) and np.all(value >= 0)),
                         f"{self.name}: property {prop} must be finite and >= 0, got {list(value)}")
        self.require(math.isfinite(self.maxConSatTime) and self.maxConSatTime >= 0,
                     f"{self.name}: property maxConSatTime must be >= 0 s, got {self.maxConSatTime}")

    def _clear(self) -> None:
        #: True once tripped, until the next start.
        self.tripped = False
        #: Why it tripped (for logs and the console).
        self.trip_reason = ""
        self._armed: set[str] = set()  # additional safeties that delivered true since start
        self._counts = np.zeros(max(self.Nj, 0), dtype=int)
        self._sat_since: list[float | None] = [None] * max(self.Nm, 0)

    # -- run time ----------------------------------------------------------------------
    def update_hook(self) -> None:
        now = self.time()
        for port in self._extra:
            status, msg = port.read()
            if status != NewData:
                continue
            if bool(getattr(msg, "data", msg)):
                self._armed.add(port.name)
            elif port.name in self._armed:
                self._trip(f"additional safety {port.name} delivered false")
        ready = len(self._armed) == len(self._extra)
        if self.Nj > 0:
            status, e = self.jointErrors.read()
            ready = ready and status != NoData
            if status == NewData:
                self._check_joint_errors(e)
        if self.Nm > 0:
            status, u = self.controlEffort.read()
            ready = ready and status != NoData
            if status == NewData:
                self._check_efforts(u, now)
        self.enable.write(ready and not self.tripped)
        self.error_out.write(self.tripped)

    def _vector(self, x: Any, size: int, port: str, prop: str) -> np.ndarray | None:
        try:
            v = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            self._trip(f"{port} delivered {type(x).__name__}, not {size} numbers")
            return None
        if v.ndim != 1:  # a vector already is its ravel (same values; ravel costs a view)
            v = v.ravel()
        if v.size != size:
            self._trip(f"{port} delivered {v.size} values, {prop} is {size}")
            return None
        if not all(map(math.isfinite, v.tolist())):  # all_finite, knowing v is 1-D float
            self._trip(f"{port} delivered non-finite values {list(v)}")
            return None
        return v

    def _check_joint_errors(self, x: Any) -> None:
        e = self._vector(x, self.Nj, "jointErrors", "Nj")
        if e is None:
            return
        limits = self.maxJointErrors
        if isinstance(limits, np.ndarray) and limits.shape == e.shape == self._counts.shape:
            # on floats: numpy costs microseconds a call on three entries; the array is
            # only rebuilt when a count changes
            old = self._counts.tolist()
            counts = [c + 1 if abs(v) > m else 0 for v, m, c in zip(e.tolist(), limits.tolist(), old)]
            if counts != old:
                self._counts = np.array(counts, dtype=int)
        else:
            self._counts = np.where(np.abs(e) > limits, self._counts + 1, 0)
            counts = self._counts.ravel().tolist()
        for i, c in enumerate(counts):
            if c > MAX_CONSECUTIVE_ERRORS:
                self._trip(f"joint error {i + 1} is {e[i]:g}, above {self.maxJointErrors[i]:g} for "
                           f"{self._counts[i]} consecutive samples")

    def _check_efforts(self, x: Any, now: float) -> None:
        u = self._vector(x, self.Nm, "controlEffort", "Nm")
        if u is None:
            return
        # floats instead of numpy scalars (indexing an array costs as much as the test)
        us = u.tolist()
        sats = self.motorSaturations
        sats = sats.tolist() if isinstance(sats, np.ndarray) and sats.ndim == 1 else sats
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
