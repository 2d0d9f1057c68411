"""Test bus descriptions and a scripted plant for the simulated-bus tests.

The buses here use only the built-in ``InertiaPlant`` or ``ScriptedPlant`` below, so the
tests do not depend on SERGIO's models.
"""
from __future__ import annotations

import copy
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # importlib must find ScriptedPlant by "simbus_testkit:ScriptedPlant"
    sys.path.insert(0, _HERE)

VOLTS_PER_BIT = 5.0 / 2046      # analogOuts (tue-interfaces.md)
PWM_VOLTS_PER_BIT = 5.0 / -1023  # pwmDutyMotors
AMP_GAIN = 10.0                 # [A/V]
KT = 0.0292                     # [Nm/A]
CPR = 2000                      # encoder counts per motor revolution


class ScriptedPlant:
    """A plant whose motors turn at fixed velocities (``overrides["velocity"]`` [rad/s])
    and whose sensors are set by the test; it records torques, brakes and injections."""

    def __init__(self, params_path: str | None, rng: np.random.Generator, overrides: dict | None = None) -> None:
        o = overrides or {}
        self.n_motors = int(o.get("n_motors", 2))
        self.velocity = np.array(o.get("velocity", [0.0] * self.n_motors), dtype=float)
        self.angles = np.array(o.get("initial_angles", [0.0] * self.n_motors), dtype=float)
        self.calipers = np.array(o.get("calipers", [0.3, 0.4]), dtype=float)
        self.torques = np.zeros(self.n_motors)
        self.torque_log: list[np.ndarray] = []
        self.brakes = np.zeros(self.n_motors, dtype=bool)
        self.injections: list[tuple[str, str, bool, int]] = []  # (kind, target, active, steps so far)
        self.steps = 0
        self.active_faults: set[tuple[str, str]] = set()
        self.known_faults = tuple(o.get("faults", ("wheel_blocked",)))
        self.rng = rng

    def set_motor_torques(self, torques: np.ndarray) -> None:
        self.torques = np.array(torques, dtype=float)
        self.torque_log.append(self.torques)

    def set_brakes(self, engaged: np.ndarray) -> None:
        self.brakes = np.array(engaged, dtype=bool)

    def step(self, dt: float) -> None:
        self.angles = self.angles + self.velocity * dt
        self.steps += 1

    def motor_angles(self) -> np.ndarray:
        return self.angles.copy()

    def sensors(self) -> dict[str, np.ndarray]:
        return {"calipers": self.calipers.copy()}

    def inject(self, kind: str, target: str, active: bool) -> bool:
        if kind not in self.known_faults or target not in ("wheel1", "wheel2", "legs", "trunk"):
            return False
        key = (kind, target)
        if active != (key in self.active_faults):  # probes (off while off) are not recorded
            self.injections.append((kind, target, active, self.steps))
            (self.active_faults.add if active else self.active_faults.discard)(key)
        return True


def inertia(n: int, **extra: Any) -> dict:
    """InertiaPlant parameters: small inertia, so one cycle moves a few counts."""
    return {"n_motors": n, "inertia": 1e-4, "viscous": 0.0, **extra}


def bus_dict(base: dict | None = None, torso: dict | None = None, **process_data: Any) -> dict:
    """A small bus: Slave_1001 (TUeES030: wheel1/2 on analogOuts, battery, thermistor,
    emergency), Slave_1002 (TUeES030: legs/trunk on PWM, callipers swapped), Slave_1003
    (EL2008: brakes on bits 0, 1), Slave_1004 (Dynamixel stand-in)."""
    pd = {"delay_sensors": 0, "delay_commands": 0, "frame_loss_probability": 0.0}
    pd.update(process_data)
    return {
        "process_data": pd,
        "emergency": {"cuts_power": True, "released_volts": 3.0, "pressed_volts": 0.0},
        "plants": {
            "base": base or {"class": "blocks.sim.plants:InertiaPlant",
                             "overrides": inertia(2, targets={"wheel1": 0, "wheel2": 1})},
            "torso": torso or {"class": "blocks.sim.plants:InertiaPlant",
                               "overrides": inertia(2, targets={"legs": 0, "trunk": 1},
                                                    sensors={"calipers": {"motors": [0, 1], "gain": [0.0, 0.0],
                                                                          "offset": [0.3, 0.4]}})},
        },
        "targets": {"wheel1": {"plant": "base", "motor": 0}, "wheel2": {"plant": "base", "motor": 1},
                    "legs": {"plant": "torso", "motor": 0, "calliper": 0},
                    "trunk": {"plant": "torso", "motor": 1, "calliper": 1}},
        "defaults": {"TUeES030": {
            "analog_out": {"full_scale_volts": 5.0, "full_scale_bits": 2046, "clamp_bits": 2000},
            "pwm": {"full_scale_volts": 5.0, "full_scale_bits": -1023, "clamp_bits": 1000},
            "amplifier": {"gain": AMP_GAIN, "limit": 50.0}, "motor": {"torque_constant": KT},
            "encoder": {"counts_per_rev": CPR, "bits": 16},
            "calliper": {"sensor": "calipers", "resolution": 1e-5, "bits": 16},
            "adc": {"full_scale": 3.3, "bits": 12, "noise": 0.0}, "current_noise": 0.0}},
        "slaves": {
            "Slave_1001": {"device": "TUeES030",
                           "drives": [{"output": "analogOuts", "channel": 0, "target": "wheel1", "offset_bits": 18},
                                      {"output": "analogOuts", "channel": 1, "target": "wheel2", "offset_bits": 14}],
                           "encoders": ["wheel1", "wheel2"],
                           "force_sensors": [{"kind": "battery", "volts": 24.5, "divider": 0.1},
                                             {"kind": "thermistor", "target": "wheel1", "ambient": 22.0,
                                              "winding_resistance": 0.3, "thermal_resistance": 6.6,
                                              "time_constant": 300.0},
                                             {"kind": "emergency", "line": "ebutton1"}]},
            "Slave_1002": {"device": "TUeES030",
                           "drives": [{"output": "pwmDutyMotors", "channel": 0, "target": "legs"},
                                      {"output": "pwmDutyMotors", "channel": 1, "target": "trunk"}],
                           "encoders": ["legs", "trunk"],
                           "caliphers": ["trunk", "legs"]},
            "Slave_1003": {"device": "EL2008", "bits": 8, "brakes": {0: "legs", 1: "trunk"}},
            "Slave_1004": {"device": "DynamixelBridge", "servos": ["pan", "tilt"], "max_speed": 1.0},
        },
    }


def scripted(**overrides: Any) -> dict:
    """A plant entry for ScriptedPlant."""
    return {"class": "simbus_testkit:ScriptedPlant", "overrides": overrides}


def write_bus(tmp_path: Path, d: dict, name: str = "bus.yaml") -> str:
    """Write a bus dict as YAML; return its path."""
    p = Path(tmp_path) / name
    p.write_text(yaml.safe_dump(copy.deepcopy(d)), encoding="utf-8")
    return str(p)


def torque_of_bits(bits: float, offset_bits: float = 0.0, volts_per_bit: float = VOLTS_PER_BIT) -> float:
    """The motor torque the drive chain gives for a command already quantised to bits."""
    current = max(-50.0, min(50.0, AMP_GAIN * (bits + offset_bits) * volts_per_bit))
    return KT * current


def counts(angle: float) -> int:
    """Encoder counts of a shaft angle, independent of the bus code."""
    return math.floor(angle * CPR / (2 * math.pi))


def rig(tmp_path: Path, d: dict, seed: int = 1, name: str = "Soem", **props: Any) -> Any:
    """A Harness with the SOEM master on bus ``d`` at 1 kHz, configured and started."""
    from deployer.testing import Harness

    from blocks.soem_master.soem_master_component import SoemMasterComponent
    return Harness(SoemMasterComponent, {"bus": write_bus(tmp_path, d), "seed": seed, **props},
                   name=name, period=0.001)
