"""SERGIO's test trajectories (registered with SOURCES::TrajectoryPlayer by name).

- ``sergio_base_test``: thesis 2.4.2, 14 velocity references [vx, vy, wz]: every
  combination of one, two and three directions, positive and negative; 0.75 m/s,
  0.8 rad/s; 1 s constant acceleration, 3 s constant velocity, 1 s deceleration, with 1 s
  at rest before each (chosen: lets the loop settle so every reference starts clean).
"""
from __future__ import annotations

import itertools

import numpy as np

from blocks.sources.trajectory_player import register_trajectory

LINEAR = 0.75   # [m/s] thesis 2.4.2
ANGULAR = 0.8   # [rad/s] thesis 2.4.2
RAMP, HOLD, REST = 1.0, 3.0, 1.0  # [s] thesis 2.4.2 (ramp, hold); rest chosen


def base_test_directions() -> list[np.ndarray]:
    """The 14 direction patterns: one, two and three axes, positive then negative."""
    out = []
    for k in (1, 2, 3):
        for axes in itertools.combinations(range(3), k):
            for sign in (1.0, -1.0):
                d = np.zeros(3)
                d[list(axes)] = sign
                out.append(d)
    return out


def base_test() -> tuple[np.ndarray, np.ndarray]:
    """Breakpoints (times, [vx, vy, wz]) of the base test, piecewise linear."""
    peak = np.array([LINEAR, LINEAR, ANGULAR])
    times, values, t = [0.0], [np.zeros(3)], 0.0
    for d in base_test_directions():
        v = d * peak
        for dt, value in ((REST, np.zeros(3)), (RAMP, v), (HOLD, v), (RAMP, np.zeros(3))):
            t += dt
            times.append(t)
            values.append(value)
    times.append(t + REST)
    values.append(np.zeros(3))
    return np.array(times), np.array(values)


register_trajectory("sergio_base_test", base_test())
