"""Synthetic SERGIO base logs with a hidden effect, for the tests (fast: no deployer).

The truth is ``sergio.models.base.MecanumBase`` itself, driven at the bus rate
through the bus's actuator chain (bits rounded, amplifier offsets, one cycle of
command and sensor delay as in ``sergio/bus.yaml``) by a plain robot-space PI
velocity loop on quantised encoders. The diagnosis does not depend on the
controller, so a simpler one than the thesis's serves. The log has the
deployer's column names (``Encoders.out[i]``, ``Addition.out[i]``).

Hidden effects: ``offset_bits`` (per wheel, extra amplifier offset),
``extra_delay`` (cycles of sensor delay), ``frame_loss`` (burst probability per
cycle), and plant overrides (``drive.stiffness``, ``kinematics.wheel_radius``).
"""

from __future__ import annotations

from collections import deque
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

TS = 0.001
COUNTS = 2000                                  # per motor revolution
GAIN, INTEGRATOR = np.array([180.0, 180.0, 80.0]), np.array([30.0, 30.0, 7.0])  # table 2.1


def reference(t: np.ndarray, segments: Sequence[tuple[int, float]], ramp: float = 0.7,
              hold: float = 1.0, rest: float = 0.4) -> np.ndarray:
    """Velocity references [vx, vy, wphi]: per (direction, speed) a ramp, hold, ramp, rest."""
    out = np.zeros((t.size, 3))
    start = rest
    for direction, speed in segments:
        up = abs(speed) / ramp
        times = np.array([start, start + up, start + up + hold, start + 2 * up + hold])
        out[:, direction] += np.interp(t, times, [0.0, speed, speed, 0.0], left=0.0, right=0.0)
        start = times[-1] + rest
    return out


def duration(segments: Sequence[tuple[int, float]], ramp: float = 0.7, hold: float = 1.0,
             rest: float = 0.4) -> float:
    """Length [s] of the reference for ``segments``."""
    return rest + sum(2 * abs(s) / ramp + hold + rest for _, s in segments)


def base_log(path: str | Path, segments: Sequence[tuple[int, float]] = ((0, 0.5), (0, -0.5)),
             hidden: Mapping[str, Any] | None = None, seed: int = 0) -> Path:
    """Simulate and write a base log with the ``hidden`` effects; return its path."""
    from sergio.models.base import MecanumBase
    from sergio.diagnose.log import actuators
    hidden = dict(hidden or {})
    physics = {k: v for k, v in hidden.items() if "." in k}
    plant = MecanumBase(overrides=physics)
    chain = actuators(("wheel1", "wheel2", "wheel3", "wheel4"))
    extra = np.asarray(hidden.get("offset_bits", np.zeros(4)), dtype=float)
    loss = float(hidden.get("frame_loss", 0.0))
    rng = np.random.default_rng(seed)
    n = int(round(duration(segments) / TS))
    t = np.arange(n) * TS
    ref = reference(t, segments)
    r_nom = 0.075 * 1.0147
    T_nom = plant.T * plant.radius[:, None] / r_nom            # the script's kinematics
    pinv, ttau = np.linalg.pinv(T_nom), np.linalg.pinv(T_nom.T)
    sensors: deque = deque([np.zeros(4)] * (1 + int(hidden.get("extra_delay", 0))))
    integral = np.zeros(3)
    last, t_last = np.zeros(4), -TS
    command = np.zeros(4) - chain.offset_bits                  # the script compensates them
    applied = command.copy()                                   # read by the master next cycle
    wheels = np.zeros((n, 4))
    bits = np.zeros((n, 4))
    lost_left = 0
    per_bit = chain.nm_per_bit
    for k in range(n):
        counts = np.floor(plant.motor_angles() * COUNTS / (2 * np.pi) + 1e-9)
        sensors.append(counts * (2 * np.pi / COUNTS) / plant.n)
        seen = sensors.popleft()
        lost = lost_left > 0 or rng.random() < loss
        lost_left = (lost_left - 1) if lost_left > 0 else (int(rng.integers(1, 5)) - 1 if lost else 0)
        if not lost:
            velocity = pinv @ (seen - last) / (t[k] - t_last)
            last, t_last = seen, t[k]
            error = ref[k] - velocity
            integral += error * TS
            force = GAIN * (error + 2 * np.pi * INTEGRATOR * integral)
            command = ttau @ force / plant.n / per_bit - chain.offset_bits
            wheels[k] = seen
        else:
            wheels[k] = wheels[k - 1] if k else 0.0
        bits[k] = command
        torque = chain.torque(applied, chain.offset_bits + extra)
        if not lost:
            applied = command
        plant.set_motor_torques(torque)
        plant.step(TS)
    header = ["time"] + [f"Encoders.out[{i}]" for i in range(4)] + [f"Addition.out[{i}]" for i in range(4)]
    table = np.column_stack([t, wheels, bits])
    path = Path(path)
    np.savetxt(path, table, delimiter=",", header=",".join(header), comments="", fmt="%.10g")
    return path
