"""Fault injection of the simulated bus: windows in simulated time, and what is active now.

A fault is (kind, target, [start, start + duration), magnitude). Bus-level kinds are
applied by the slaves; plant-level kinds are switched on and off in the plant through
``plant.inject(kind, target, active)`` at the edges of their window.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

#: Bus-level fault kinds, what they do, and the unit of their magnitude.
BUS_KINDS: dict[str, str] = {
    "frame_loss": "the process-data frame is lost every cycle of the window (target: any slave or 'bus')",
    "encoder_freeze": "the encoder counter stops counting; counts missed stay missed",
    "encoder_jump": "the encoder reading is offset by magnitude counts during the window",
    "motor_disconnected": "no current flows in the target's motor",
    "amplifier_offset": "the target's amplifier reference gets magnitude extra offset bits",
    "heartbeat_loss": "the board's timeStamp port is not written (target: a TUeES030 slave or 'bus')",
    "calliper_wrong": "the target's calliper reads magnitude metres too long",
    "brake_released": "the target's brake does not hold, whatever its bit says",
    "emergency_pressed": "the emergency line reads pressed (and, if the bus says so, power is cut)",
}
#: Plant-level kinds the bus knows by name (a plant may model more: any kind its
#: ``inject`` accepts is valid).
PLANT_KINDS: dict[str, str] = {
    "wheel_blocked": "the wheel cannot turn (plant)",
    "wheel_lifted": "the wheel is off the floor (plant)",
}
#: Magnitudes used when neither the call nor the bus YAML gives one.
DEFAULT_MAGNITUDES = {"encoder_jump": 1000.0, "amplifier_offset": 100.0, "calliper_wrong": 0.02}

_EPS = 1e-9  # window edges fall on tick times: absorb their float rounding


class FaultError(ValueError):
    """An injection names an unknown kind or target, or a bad window."""


@dataclass
class Fault:
    """One injected fault and whether it is active at the last update."""
    kind: str
    target: str
    start: float
    duration: float
    magnitude: float
    plant: str = ""  # the plant that handles it, for plant-level kinds
    active: bool = False

    def covers(self, t: float) -> bool:
        """True while ``start <= t < start + duration`` (in tick times)."""
        return self.start - _EPS <= t < self.start + self.duration - _EPS

    def describe(self) -> str:
        """One line for ``listFaults``."""
        mag = "" if math.isnan(self.magnitude) else f", magnitude {self.magnitude:g}"
        state = " (active)" if self.active else ""
        return (f"{self.kind} on {self.target} from {self.start:g} s for {self.duration:g} s"
                f"{mag}{state}")


class FaultState:
    """The bus-level faults active in one cycle: ``get(kind, name)`` gives the summed
    magnitude (NaN when the kind has none) or None when inactive."""

    __slots__ = ("active", "any")

    def __init__(self, faults: list[Fault] | None = None) -> None:
        self.active: dict[str, dict[str, float]] = {}
        for f in faults or []:
            if f.plant:
                continue
            per = self.active.setdefault(f.kind, {})
            m = 0.0 if math.isnan(f.magnitude) else f.magnitude
            per[f.target] = per.get(f.target, 0.0) + m
        self.any = bool(self.active)

    def get(self, kind: str, *names: str) -> float | None:
        """Magnitude of ``kind`` active on the first of ``names`` that has it, else None."""
        per = self.active.get(kind)
        if per is None:
            return None
        for n in names:
            if n in per:
                return per[n]
        return None

    def has(self, kind: str, *names: str) -> bool:
        """True if ``kind`` is active on any of ``names``."""
        return self.get(kind, *names) is not None


class FaultSchedule:
    """The injected faults; ``update(t)`` switches plant faults and gives the FaultState."""

    def __init__(self) -> None:
        self.faults: list[Fault] = []
        self._state = FaultState()
        self._plant_refs: dict[tuple[str, str, str], int] = {}

    def add(self, fault: Fault) -> None:
        """Schedule ``fault`` (already validated by the bus)."""
        self.faults.append(fault)

    def update(self, t: float, plants: dict[str, Any]) -> FaultState:
        """Activate and deactivate faults for time ``t``; return the bus-level state."""
        changed = False
        for f in self.faults:
            now = f.covers(t)
            if now != f.active:
                f.active = now
                changed = True
                if f.plant:
                    self._switch_plant(f, now, plants)
        if changed:
            self._state = FaultState([f for f in self.faults if f.active])
        return self._state

    def _switch_plant(self, f: Fault, on: bool, plants: dict[str, Any]) -> None:
        # overlapping windows of the same plant fault: on at the first, off after the last
        key = (f.plant, f.kind, f.target)
        n = self._plant_refs.get(key, 0)
        n_new = n + 1 if on else max(n - 1, 0)
        self._plant_refs[key] = n_new
        if (n == 0) != (n_new == 0):
            plants[f.plant].inject(f.kind, f.target, n_new > 0)

    def clear(self, plants: dict[str, Any]) -> None:
        """Remove every fault; active plant faults are switched off."""
        for (plant, kind, target), n in self._plant_refs.items():
            if n > 0:
                plants[plant].inject(kind, target, False)
        self._plant_refs.clear()
        self.faults.clear()
        self._state = FaultState()

    def describe(self) -> list[str]:
        """One line per injected fault, in injection order."""
        return [f.describe() for f in self.faults]
