"""SERGIO's test trajectories (registered with SOURCES::TrajectoryPlayer by name).

- ``sergio_base_test``: thesis 2.4.2, 14 velocity references [vx, vy, wz]: every
  combination of one, two and three directions, positive and negative; 0.75 m/s,
  0.8 rad/s; 1 s constant acceleration, 3 s constant velocity, 1 s deceleration, with 1 s
  at rest before each (chosen: lets the loop settle so every reference starts clean).
- ``sergio_torso_test``: thesis 3.6.3, joint angles [q0, q1, q2] as ROS would send them:
  start kneeled; at 1 s stand up; at 7 s bend forward and (at 13 s) back; at 19 s back to
  the start; at 25 s bend forward and (at 28 s) back; ends at 34 s. The thesis gives the
  poses only as pictures: they are chosen in spindle lengths within the limits of the
  real script (legs 0.259-0.394 m, trunk 0.360-0.456 m) and converted with the robot's
  kinematics. The references are steps: the ReferenceGenerator makes them smooth.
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


#: (time [s], leg spindle [m], trunk spindle [m]) goals of the torso test, chosen (see above)
TORSO_GOALS = [(0.0, 0.26, 0.40), (1.0, 0.39, 0.42), (7.0, 0.39, 0.37), (13.0, 0.39, 0.42),
               (19.0, 0.26, 0.40), (25.0, 0.26, 0.37), (28.0, 0.26, 0.40), (34.0, 0.26, 0.40)]


def torso_test() -> tuple[np.ndarray, np.ndarray]:
    """Breakpoints (times, [q0, q1, q2]) of the torso test: steps between the goals."""
    from sergio.custom.torso_kinematics import joint_angles
    times, values = [], []
    for k, (t, l1, l2) in enumerate(TORSO_GOALS):
        q = np.array(joint_angles(l1, l2), dtype=float)
        if k:
            times.append(t - 1e-6)  # hold the previous goal up to the step
            values.append(values[-1])
        times.append(t)
        values.append(q)
    return np.array(times), np.array(values)


register_trajectory("sergio_base_test", base_test())
register_trajectory("sergio_torso_test", torso_test())
