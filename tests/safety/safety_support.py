"""What the safety tests share: the scripts, a short base trajectory, the reaction time."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from blocks.sources.trajectory_player import register_trajectory

ROOT = Path(__file__).resolve().parents[2]
BASE_OPS = ROOT / "sergio" / "base.ops"
TORSO_OPS = ROOT / "sergio" / "torso.ops"

#: The base drives forward: at rest for 50 ms, then up to 0.5 m/s (the reference
#: generator limits the ramp to 0.7 m/s^2), and on. At FAULT_AT it moves at ~0.38 m/s.
SHORT_BASE = "safety_tests_base_forward"
register_trajectory(SHORT_BASE, (np.array([0.0, 0.05, 0.75, 100.0]),
                                 np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.5, 0.0, 0.0]])))
FAULT_AT = 0.6     # [s]
REACTION = 0.1     # [s] faults that endanger people: safe within this
