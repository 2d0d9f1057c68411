"""Reference trajectories of the FRF measurement scripts (``sergio/frf_*.ops``).

Importing this module registers them for ``SOURCES::TrajectoryPlayer``:

* ``sergio_torso_frf_legs`` / ``sergio_torso_frf_trunk``: spindle-length goals [legs,
  trunk] in m (thesis 3.6.1): the rest pose for the first 1.5 s (the brakes release
  only 1 s after the loop starts: SOEM::DigitalOuts writes nothing in its first second),
  then the middle of the screws' ranges with a 0.1 Hz, 0.01 m sine on the measured
  screw, which keeps it moving against its static friction. The
  ``SOURCES::ReferenceGenerator`` behind the player turns the jump to the middle into a
  smooth move (0.024 m/s, 0.024 m/s^2). They end after 45 s, which ends the run.
"""
from __future__ import annotations

import numpy as np

from blocks.sources.trajectory_player import register_trajectory

#: [m] where the torso stands at start-up (sergio/params/torso.yaml, as torso.ops assumes)
REST = np.array([0.26, 0.40])
#: [m] middle of the screws' ranges (the real scripts' limits 0.259..0.394, 0.360..0.456)
CENTRE = np.array([0.3265, 0.408])
HOLD = 1.5            # [s] at rest before moving
AMPLITUDE = 0.01      # [m] thesis 3.6.1
FREQUENCY = 0.1       # [Hz] thesis 3.6.1
DURATION = 45.0       # [s] about 6 s to reach the middle, then four periods of the sine


def torso_frf(joint: int):
    """The goal function for screw ``joint`` (0 legs, 1 trunk)."""
    def goal(t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float).reshape(-1)
        out = np.tile(CENTRE, (t.size, 1))
        out[:, joint] += AMPLITUDE * np.sin(2 * np.pi * FREQUENCY * (t - HOLD))
        out[t < HOLD] = REST
        return out
    return goal


register_trajectory("sergio_torso_frf_legs", torso_frf(0), DURATION)
register_trajectory("sergio_torso_frf_trunk", torso_frf(1), DURATION)
