"""What SERGIO's motor drives accept: a torque command, clipped to the motor's peak."""
from __future__ import annotations

import math
from typing import Any

import numpy as np


def clip_torques(t: np.ndarray, limit: Any) -> np.ndarray:
    """``np.where(np.isfinite(t), t, 0.0).clip(-limit, limit)``, on floats for a
    positive limit (no tie at zero, so the same values, signed zeros included)."""
    if isinstance(limit, (float, int)):  # a plain number: no broadcast_to (microseconds a call)
        lim = [float(limit)] * len(t)
    else:
        lim = np.broadcast_to(limit, t.shape).tolist()
    if not all(m > 0.0 for m in lim):
        return np.where(np.isfinite(t), t, 0.0).clip(-limit, limit)
    return np.array([(-m if v < -m else m if v > m else v) if math.isfinite(v) else 0.0
                     for v, m in zip(t.tolist(), lim)])
