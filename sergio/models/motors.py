"""What SERGIO's motor drives accept: a torque command, clipped to the motor's peak."""
from __future__ import annotations

import math
from typing import Any

import numpy as np


def torque_values(torques: Any) -> list[float]:
    """The torques of ``set_motor_torques`` as a flat list of floats: a list of floats
    (what the simulated bus hands over) as it is, anything else through numpy
    (``np.asarray(torques, dtype=float).reshape(-1)``, the same values)."""
    if type(torques) is list and all(type(v) is float for v in torques):
        return torques
    return np.asarray(torques, dtype=float).reshape(-1).tolist()


def clip_torques(t: np.ndarray | list[float], limit: Any) -> np.ndarray:
    """``np.where(np.isfinite(t), t, 0.0).clip(-limit, limit)``, on floats for a
    positive limit (no tie at zero, so the same values, signed zeros included).
    ``t`` is a 1-D array or a list of floats."""
    values = t.tolist() if isinstance(t, np.ndarray) else t
    if isinstance(limit, (float, int)):  # a plain number: no broadcast_to (microseconds a call)
        if limit > 0.0:
            m = float(limit)
            return np.array([(-m if v < -m else m if v > m else v) if math.isfinite(v) else 0.0
                             for v in values])
    else:
        lim = np.broadcast_to(limit, (len(values),)).tolist()
        if all(m > 0.0 for m in lim):
            return np.array([(-m if v < -m else m if v > m else v) if math.isfinite(v) else 0.0
                             for v, m in zip(values, lim)])
    t = np.asarray(t, dtype=float)
    return np.where(np.isfinite(t), t, 0.0).clip(-limit, limit)
