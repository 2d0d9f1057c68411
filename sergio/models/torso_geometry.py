"""Torso geometry for the physical model: spindle, knee and gas-spring lengths with their derivatives.

The plant's own copy of the real robot's conversion constants (tue-interfaces.md,
SERGIOCUSTOM::ConversionSpindleAngle and InitCalipherToSpindle; thesis appendix B.3 with
the dimensions folded in), plus the derivatives the dynamics need (lever arms by
virtual work, the knee's coupling dq1/dq0). ``sergio.custom.torso_kinematics`` holds the
same numbers for the components; the tests check that both agree, so the model does
not depend on the component code.

Angles in rad, lengths in m; functions take floats or numpy arrays.
"""
from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

FloatOrArray = float | np.ndarray

# l1^2 = C1 + C2 cos(q0 + C3)  (legs, lead screw 1);  l2^2 = C4 + C5 cos(q2 - C6)  (trunk)
C1, C2, C3 = 0.150052, -0.115090, 0.614223
C4, C5, C6 = 0.174737, -0.064849, 0.205912
# knee: X1^2 = C7 - C8 cos(q0 + C9), X2 = acos((C10 - X1^2)/(C11 X1)),
# X3 = acos((C12 - X1^2)/(C13 X1)), q1 = C14 - X2 - X3
C7, C8, C9 = 0.171033, 0.107369, 0.756629
C10, C11, C12, C13, C14 = -0.133132, -0.779956, 0.132722, -0.155586, 2.913677
# gas springs (a calliper on one of each pair): x_leg^2 = GS1_A - GS1_B cos(q0 + C9),
# x_trunk^2 = GS2_A - GS2_B cos(q2 - GS2_OFFSET)  (InitCalipherToSpindle's inverse formulas)
GS1_A, GS1_B = 0.157277, 0.102398
GS2_A, GS2_B, GS2_OFFSET = 0.154980, 0.060929, 0.220697


def leg_spindle(q0: FloatOrArray) -> FloatOrArray:
    """Leg lead-screw length l1 from the ankle angle q0."""
    return np.sqrt(C1 + C2 * np.cos(q0 + C3))


def trunk_spindle(q2: FloatOrArray) -> FloatOrArray:
    """Trunk lead-screw length l2 from the hip angle q2."""
    return np.sqrt(C4 + C5 * np.cos(q2 - C6))


def ankle(l1: FloatOrArray) -> FloatOrArray:
    """Ankle angle q0 from the leg lead-screw length (saturates outside the geometry)."""
    return np.arccos(np.clip((np.square(l1) - C1) / C2, -1.0, 1.0)) - C3


def hip(l2: FloatOrArray) -> FloatOrArray:
    """Hip angle q2 from the trunk lead-screw length (saturates outside the geometry)."""
    return np.arccos(np.clip((np.square(l2) - C4) / C5, -1.0, 1.0)) + C6


def leg_lever(q0: FloatOrArray) -> FloatOrArray:
    """dl1/dq0 [m/rad]: joint torque = lever * screw force (virtual work; equals
    d_ls1 sin(theta_ls1) of thesis eq. 3.28)."""
    return -C2 * np.sin(q0 + C3) / (2.0 * leg_spindle(q0))


def trunk_lever(q2: FloatOrArray) -> FloatOrArray:
    """dl2/dq2 [m/rad], the trunk's lever arm d_ls2 sin(theta_ls2)."""
    return -C5 * np.sin(q2 - C6) / (2.0 * trunk_spindle(q2))


def knee(q0: FloatOrArray) -> tuple[FloatOrArray, FloatOrArray]:
    """Knee angle q1 and its coupling dq1/dq0 through the four-bar (about 2, thesis 3.6.1)."""
    u = C7 - C8 * np.cos(q0 + C9)                 # X1^2
    du = C8 * np.sin(q0 + C9)
    x1 = np.sqrt(u)
    dx1 = du / (2.0 * x1)
    q1 = C14
    dq1 = 0.0
    for num, den in ((C10, C11), (C12, C13)):
        a = (num - u) / (den * x1)
        w = den * x1   # squared as w * w, not ** 2: numba's is that, libm's pow may differ
        da = (-du * den * x1 - (num - u) * den * dx1) / (w * w)
        a = np.clip(a, -1.0, 1.0)
        q1 = q1 - np.arccos(a)
        dq1 = dq1 + da / np.sqrt(np.maximum(1.0 - a * a, 1e-12))
    return q1, dq1


def leg_gas_spring(q0: FloatOrArray) -> tuple[FloatOrArray, FloatOrArray]:
    """Length of the legs' gas springs (B-F) and its derivative d/dq0."""
    x = np.sqrt(GS1_A - GS1_B * np.cos(q0 + C9))
    return x, GS1_B * np.sin(q0 + C9) / (2.0 * x)


def trunk_gas_spring(q2: FloatOrArray) -> tuple[FloatOrArray, FloatOrArray]:
    """Length of the trunk's gas springs (I-K) and its derivative d/dq2."""
    x = np.sqrt(GS2_A - GS2_B * np.cos(q2 - GS2_OFFSET))
    return x, GS2_B * np.sin(q2 - GS2_OFFSET) / (2.0 * x)


@register_jitable
def clip_unit(x: float) -> float:
    """``min(1.0, max(-1.0, x))`` as conditionals (the builtins' result, NaN included;
    the builtins cost a quarter microsecond a call)."""
    m = x if x > -1.0 else -1.0
    return m if m < 1.0 else 1.0


@register_jitable
def levers_and_knee(l1: float, l2: float) -> tuple[float, float, float, float, float, float]:
    """Scalar fast path for the integrator: (q0, q2, dl1/dq0, dl2/dq2, q1, dq1/dq0) from
    the spindle lengths; the same formulas as the functions above, on floats."""
    q0 = math.acos(clip_unit((l1 * l1 - C1) / C2)) - C3
    q2 = math.acos(clip_unit((l2 * l2 - C4) / C5)) + C6
    lever1 = -C2 * math.sin(q0 + C3) / (2.0 * l1)
    lever2 = -C5 * math.sin(q2 - C6) / (2.0 * l2)
    u = C7 - C8 * math.cos(q0 + C9)
    du = C8 * math.sin(q0 + C9)
    x1 = math.sqrt(u)
    dx1 = du / (2.0 * x1)
    q1, dq1 = C14, 0.0
    for num, den in ((C10, C11), (C12, C13)):
        a = (num - u) / (den * x1)
        w = den * x1   # squared as w * w, not ** 2: numba's is that, libm's pow may differ
        da = (-du * den * x1 - (num - u) * den * dx1) / (w * w)
        a = clip_unit(a)
        q1 -= math.acos(a)
        b = 1.0 - a * a
        dq1 += da / math.sqrt(1e-12 if 1e-12 > b else b)  # max(b, 1e-12), as the builtin
    return q0, q2, lever1, lever2, q1, dq1
