"""A stand-in for SERGIO's Dynamixel bridge slave (head and laser servos).

The real bridge's process data is not documented in the thesis or the interface page,
so this models only what a script plausibly needs: input ``goalPositions`` (AnalogMsg
[rad], one per servo) and ``torqueEnable`` (bool); outputs ``presentPositions``
(AnalogMsg [rad]) and ``moving`` (DigitalMsg, one per servo). With torque enabled each
servo moves to its goal at ``max_speed`` [rad/s]; without, it stays where it is.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from deployer.core.msgs import AnalogMsg, DigitalMsg

from .faults import FaultState
from .slave import Actuation, SampleContext, SimSlave, message_values, read_latest
from .spec import DynamixelSpec

_AT_GOAL = 1e-3  # [rad] closer than this counts as arrived (not moving)


class DynamixelBridge(SimSlave):
    """Rate-limited servos behind one slave (a documented stand-in)."""

    def __init__(self, spec: DynamixelSpec) -> None:
        super().__init__(spec.name)
        self.spec = spec
        self.positions = np.array(spec.initial, dtype=float)
        self.goals = self.positions.copy()
        # the record's goals that self.goals was built from: read hands it back while no
        # goal arrives, so apply need not build the same array again
        self._goals_record = tuple(self.goals.tolist())
        self.enabled = False

    def bind(self, service: Any) -> None:
        super().bind(service)
        n = len(self.spec.servos)
        self.in_goals = service.add_input("goalPositions", "AnalogMsg", doc=f"{n} servo goals [rad]")
        self.in_enable = service.add_input("torqueEnable", "bool", doc="servo torque on")
        self.out_pos = service.add_output("presentPositions", "AnalogMsg", doc=f"{n} servo angles [rad]")
        self.out_moving = service.add_output("moving", "DigitalMsg", doc=f"{n} servo moving flags")

    def initial_record(self) -> tuple:
        return (False, tuple(self.spec.initial))

    def sample(self, ctx: SampleContext, fs: FaultState, noise: np.ndarray) -> tuple:
        if self.enabled:
            moving = [abs(g - p) > _AT_GOAL for g, p in zip(self.goals.tolist(), self.positions.tolist())]
        else:
            moving = [False] * len(self.positions)
        return (AnalogMsg(self.positions.copy()), DigitalMsg(moving))

    def write(self, snapshot: tuple, fs: FaultState) -> None:
        self.out_pos.write(snapshot[0])
        self.out_moving.write(snapshot[1])

    def read(self) -> tuple:
        en = read_latest(self.in_enable)
        msg = read_latest(self.in_goals)
        enabled = bool(en) if isinstance(en, (bool, np.bool_)) else False
        if msg is None:
            return (enabled, self._goals_record)
        goals = self.goals.tolist()
        vals = message_values(msg)
        for i in range(min(len(vals), len(goals))):
            try:
                v = float(vals[i])
            except (TypeError, ValueError):
                v = math.nan
            if math.isfinite(v):
                goals[i] = v
            else:
                self.complain_once("goalPositions:nan", "goalPositions: non-numeric or non-finite goal; that servo keeps its goal")
        return (enabled, tuple(goals))

    def apply(self, record: tuple, fs: FaultState, act: Actuation) -> None:
        self.enabled = record[0]
        if record[1] is not self._goals_record:
            self.goals = np.array(record[1], dtype=float)
            self._goals_record = record[1]

    def advance(self, dt: float, act: Actuation) -> None:
        if self.enabled:
            step = self.spec.max_speed * dt
            self.positions = self.positions + np.clip(self.goals - self.positions, -step, step)
