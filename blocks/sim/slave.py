"""The base of the simulated EtherCAT slaves, and what the bus hands them each cycle.

A cycle of one slave, as the bus runs it: ``sample`` (what the board measures now,
kept until the process data carries it to the master), ``write`` (put a sample on the
output ports), ``read`` (take the input ports into a board-input record, which the
process data carries to the board), ``apply`` (a record reaches the board: drive the
plants), ``advance`` (the board's own state, e.g. motor temperature, over one period).
"""
from __future__ import annotations

import logging
from typing import Any

import numpy as np

from deployer.core import NoData

from .faults import FaultState

log = logging.getLogger("deployer")


class SampleContext:
    """The plants as the boards see them at the sampling instant of one cycle."""

    __slots__ = ("t", "angles", "_plants", "_sensors")

    def __init__(self, t: float, plants: dict[str, Any]) -> None:
        self.t = t
        self._plants = plants
        # plain floats: the boards index single entries, which is slow on numpy arrays
        self.angles = {name: np.asarray(p.motor_angles(), dtype=float).tolist() for name, p in plants.items()}
        self._sensors: dict[str, dict] = {}

    def sensor(self, plant: str, name: str) -> np.ndarray:
        """The plant's sensor ``name`` (plant ``sensors()`` is called once per cycle)."""
        s = self._sensors.get(plant)
        if s is None:
            s = self._sensors[plant] = self._plants[plant].sensors()
        return np.asarray(s[name], dtype=float)


class Actuation:
    """What the boards command to the plants in one cycle."""

    __slots__ = ("torques", "brakes", "currents", "power_cut")

    def __init__(self, torques: dict[str, list[float]], brakes: dict[str, list[bool]],
                 currents: dict[str, float], power_cut: bool) -> None:
        self.torques = torques      # plant -> motor torques [Nm], one float per motor
        self.brakes = brakes        # plant -> brake engaged per motor, for plants with wired brakes
        self.currents = currents    # target -> amplifier current [A]
        self.power_cut = power_cut  # an emergency line is pressed and it cuts the power


class SimSlave:
    """One simulated slave; subclasses implement the cycle methods."""

    #: Normal random numbers this slave consumes per cycle (drawn for it by the bus, so
    #: the streams stay aligned whatever the faults do).
    n_noise = 0

    def __init__(self, name: str) -> None:
        self.name = name
        self.service: Any = None
        self._complained: set[str] = set()

    def complain_once(self, key: str, message: str) -> None:
        """Log a bad-data message once per port and kind."""
        if key not in self._complained:
            self._complained.add(key)
            log.warning("%s.%s", self.service.full_name if self.service is not None else self.name, message)

    def bind(self, service: Any) -> None:
        """Create the ports in ``service``."""
        self.service = service

    def initial_record(self) -> Any:
        """The board-input record before any process data arrived (all outputs off)."""
        return ()

    def sample(self, ctx: SampleContext, fs: FaultState, noise: np.ndarray) -> Any:
        """What the board measures now (a record of fresh messages for ``write``)."""
        return ()

    def write(self, snapshot: Any, fs: FaultState) -> None:
        """Write a sample to the output ports."""

    def read(self) -> Any:
        """The input ports' latest values, as a board-input record."""
        return ()

    def apply(self, record: Any, fs: FaultState, act: Actuation) -> None:
        """The board receives ``record``: add its effect to ``act``."""

    def advance(self, dt: float, act: Actuation) -> None:
        """The board's own dynamics over ``dt``."""


def read_latest(port: Any) -> Any:
    """The port's latest sample (new or old), None when it never received one."""
    status, sample = port.read()
    return None if status == NoData else sample


def message_values(msg: Any) -> list:
    """The ``values`` of an AnalogMsg/DigitalMsg as a list ([] for None or no values)."""
    values = getattr(msg, "values", None)
    if values is None:
        return []
    try:
        return list(values)
    except TypeError:
        return []
