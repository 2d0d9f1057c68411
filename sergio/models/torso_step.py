"""The per-cycle maths of SERGIO's torso (models/torso.py) as one compilable function.

``substeps`` advances the two spindles over the substeps of one bus cycle: the load of
gravity and gas springs at the motors, the end stops, and the set-valued friction (so
that the screws and brakes hold exactly). ``load`` is the same load for the model's
own callers. Written once in numba's subset, it runs compiled by numba or, with
``--no-jit``, as Python, with the operations of the float form it replaces in the same
order.

The constants array ``c`` (Torso._step_constants) holds the scalars at G..SPRINGS and
two entries (legs, trunk) from each per-drive index on.
"""
from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from sergio.models import torso_geometry as geo

G, L1, L2, L3, P1, P2, P3, COM, ARMS, SPRINGS = range(10)
GAIN, N_SPRINGS, SPRING_LOAD, SPRING_RISE, GS_LONG, GS_SHORT = 10, 12, 14, 16, 18, 20
L_MIN, L_MAX, K_ES, C_ES, COULOMB, PROP, DIRECTION, K_A = 22, 24, 26, 28, 30, 32, 34, 36
N_C = 38


@register_jitable
def joint_load(q0: float, q1: float, dq1: float, q2: float, c: np.ndarray) -> tuple[float, float]:
    """Generalised forces [Q0, Q2] [Nm] of gravity and gas springs (thesis eq. 3.36-3.37)."""
    g, m4 = c[G], c[ARMS]
    a1, a2, a3 = q0, q1 - q0, q2 - q1 + q0
    c1, c2, c3, c3m = math.cos(a1), math.cos(a2), math.cos(a3 + c[COM]), math.cos(a3)
    q_0 = g * ((c[P1] + c[L1] * m4) * c1 + (c[P2] * c2 + c[L2] * m4 * c2) * (dq1 - 1.0)
               + (c[P3] * c3 + c[L3] * m4 * c3m) * (1.0 - dq1))
    q_2 = g * (c[P3] * c3 + c[L3] * m4 * c3m)
    if c[SPRINGS] != 0.0:
        x1 = math.sqrt(geo.GS1_A - geo.GS1_B * math.cos(q0 + geo.C9))
        dx1 = geo.GS1_B * math.sin(q0 + geo.C9) / (2.0 * x1)
        x2 = math.sqrt(geo.GS2_A - geo.GS2_B * math.cos(q2 - geo.GS2_OFFSET))
        dx2 = geo.GS2_B * math.sin(q2 - geo.GS2_OFFSET) / (2.0 * x2)
        f1 = c[SPRING_LOAD] + c[SPRING_RISE] * (c[GS_LONG] - x1) / (c[GS_LONG] - c[GS_SHORT])
        f2 = (c[SPRING_LOAD + 1] + c[SPRING_RISE + 1] * (c[GS_LONG + 1] - x2)
              / (c[GS_LONG + 1] - c[GS_SHORT + 1]))
        q_0 -= c[N_SPRINGS] * f1 * dx1
        q_2 -= c[N_SPRINGS + 1] * f2 * dx2
    return q_0, q_2


@register_jitable
def load(l1: float, l2: float, c: np.ndarray) -> tuple[float, float]:
    """Motor torques [Nm] (legs, trunk) that balance gravity and gas springs at spindle
    lengths ``l1``, ``l2``: the joint load over dtheta_m/dq."""
    q0, q2, lever1, lever2, q1, dq1 = geo.levers_and_knee(l1, l2)
    q_0, q_2 = joint_load(q0, q1, dq1, q2, c)
    return q_0 / (c[GAIN] * lever1), q_2 / (c[GAIN + 1] * lever2)


def substeps(n_sub: int, h: float, tau: np.ndarray, brake: np.ndarray, l: np.ndarray,
             v: np.ndarray, c: np.ndarray) -> None:
    """Advance the spindle lengths ``l`` and velocities ``v`` in place by ``n_sub``
    substeps of ``h`` under motor torques ``tau`` and brake holding torques ``brake``."""
    for _ in range(n_sub):
        load1, load2 = load(l[0], l[1], c)
        for i in range(2):
            li, vi = l[i], v[i]
            ld = load1 if i == 0 else load2
            stop = 0.0
            if li < c[L_MIN + i]:          # unilateral spring-dampers: push out, never pull
                s = c[K_ES + i] * (li - c[L_MIN + i]) + c[C_ES + i] * vi
                stop = 0.0 if 0.0 < s else s              # min(s, 0.0), as the builtin
            elif li > c[L_MAX + i]:
                s = c[K_ES + i] * (li - c[L_MAX + i]) + c[C_ES + i] * vi
                stop = 0.0 if 0.0 > s else s              # max(s, 0.0)
            base = c[COULOMB + i] + c[PROP + i] * abs(ld) + brake[i]
            k = h / c[K_A + i]
            v_free = vi + k * (tau[i] - ld - stop)
            a_up, a_down = k * (base + c[DIRECTION + i]), k * (base - c[DIRECTION + i])
            if v_free > a_up:
                vi = v_free - a_up
            elif v_free < -a_down:
                vi = v_free + a_down
            else:
                vi = 0.0                   # static friction (or the brake) holds
            v[i] = vi
            l[i] = li + h * vi
