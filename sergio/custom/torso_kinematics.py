"""SERGIO's torso geometry: joint angles <-> lead-screw (spindle) and gas-spring lengths.

One place for the constants of the real robot's SERGIOCUSTOM components (the cosine
rules of thesis appendix B.3 with the mechanism's dimensions folded into C1..C14), so
the components and the simulator use the same numbers.

Joints: ankle ``q0`` (driven by lead screw 1, the "leg" spindle ``l1``), knee ``q1``
(coupled to q0 by the four-bar mechanism), hip ``q2`` (lead screw 2, the "trunk"
spindle ``l2``). Angles in rad, lengths in m. Every function accepts floats or numpy
arrays and returns the same shape.
"""
from __future__ import annotations

import math

import numpy as np

FloatOrArray = float | np.ndarray

# Spindle lengths: l1^2 = C1 + C2 cos(q0 + C3), l2^2 = C4 + C5 cos(q2 - C6).
C1 = 0.150052
C2 = -0.115090
C3 = 0.614223
C4 = 0.174737
C5 = -0.064849
C6 = 0.205912
# Knee through the four-bar: X1^2 = C7 - C8 cos(q0 + C9), X2 = acos((C10 - X1^2)/(C11 X1)),
# X3 = acos((C12 - X1^2)/(C13 X1)), q1 = C14 - X2 - X3.
C7 = 0.171033
C8 = 0.107369
C9 = 0.756629
C10 = -0.133132
C11 = -0.779956
C12 = 0.132722
C13 = -0.155586
C14 = 2.913677

#: Joint ranges of the spindle formulas (the cosine argument spans [0, pi]) [rad].
Q0_MIN, Q0_MAX = -0.614223, 2.527369
Q2_MIN, Q2_MAX = 0.205912, 3.347504

# Gas springs (one calliper on each): x_leg^2 = GS1_A + GS1_B cos(q0 + C9),
# x_trunk^2 = GS2_A + GS2_B cos(q2 - GS2_OFFSET).
GS1_A = 0.157277
GS1_B = -0.102398
GS2_A = 0.154980
GS2_B = -0.060929
GS2_OFFSET = 0.220697

#: The callipers count 0.01 mm in 16 bits: the reading wraps at this length [m].
CALLIPER_WRAP = 0.65536
#: A reading below this has wrapped (the mechanism never puts a calliper there) [m].
CALLIPER_WRAPPED_BELOW = 0.1

# Trunk lead-screw angle to the trunk: cos(th) = (l2^2 - TH_A) / (2 D_LS2 l2).
TH_A = 0.1623
D_LS2 = 0.079


def clamp_angles(q0: FloatOrArray, q2: FloatOrArray) -> tuple[FloatOrArray, FloatOrArray]:
    """Clamp ankle and hip angles to the range of the spindle formulas."""
    return np.clip(q0, Q0_MIN, Q0_MAX), np.clip(q2, Q2_MIN, Q2_MAX)


def leg_spindle_length(q0: FloatOrArray) -> FloatOrArray:
    """Lead-screw length of the legs from the ankle angle (clamped to its range) [m]."""
    q0 = np.clip(q0, Q0_MIN, Q0_MAX)
    return np.sqrt(C1 + C2 * np.cos(q0 + C3))


def trunk_spindle_length(q2: FloatOrArray) -> FloatOrArray:
    """Lead-screw length of the trunk from the hip angle (clamped to its range) [m]."""
    q2 = np.clip(q2, Q2_MIN, Q2_MAX)
    return np.sqrt(C4 + C5 * np.cos(q2 - C6))


def spindle_lengths(q0: FloatOrArray, q2: FloatOrArray) -> tuple[FloatOrArray, FloatOrArray]:
    """Forward: (l1, l2) from (q0, q2), angles clamped to their ranges."""
    return leg_spindle_length(q0), trunk_spindle_length(q2)


#: Spindle length ranges the formulas can produce [m].
L1_MIN, L1_MAX = float(leg_spindle_length(Q0_MIN)), float(leg_spindle_length(Q0_MAX))
L2_MIN, L2_MAX = float(trunk_spindle_length(Q2_MIN)), float(trunk_spindle_length(Q2_MAX))


def ankle_angle(l1: FloatOrArray) -> FloatOrArray:
    """Inverse: q0 from the leg spindle length; a length outside [L1_MIN, L1_MAX] saturates."""
    return np.arccos(np.clip((np.square(l1) - C1) / C2, -1.0, 1.0)) - C3


def hip_angle(l2: FloatOrArray) -> FloatOrArray:
    """Inverse: q2 from the trunk spindle length; a length outside [L2_MIN, L2_MAX] saturates."""
    return np.arccos(np.clip((np.square(l2) - C4) / C5, -1.0, 1.0)) + C6


def knee_angle(q0: FloatOrArray) -> FloatOrArray:
    """Knee angle q1 from the ankle angle through the four-bar mechanism.

    The four-bar closes only for q0 in about [-0.09, 1.11] rad (the spindle limits keep
    the robot inside); beyond that the arccos arguments are clipped, so q1 saturates
    instead of becoming NaN.
    """
    x1_sq = C7 - C8 * np.cos(q0 + C9)
    x1 = np.sqrt(x1_sq)
    x2 = np.arccos(np.clip((C10 - x1_sq) / (C11 * x1), -1.0, 1.0))
    x3 = np.arccos(np.clip((C12 - x1_sq) / (C13 * x1), -1.0, 1.0))
    return C14 - x2 - x3


def joint_angles(l1: FloatOrArray, l2: FloatOrArray) -> tuple[FloatOrArray, FloatOrArray, FloatOrArray]:
    """Inverse: (q0, q1, q2) from the spindle lengths (l1, l2)."""
    q0 = ankle_angle(l1)
    return q0, knee_angle(q0), hip_angle(l2)


def leg_gas_spring_length(q0: FloatOrArray) -> FloatOrArray:
    """Length of the legs' gas spring (where its calliper sits) from q0 [m]."""
    return np.sqrt(GS1_A + GS1_B * np.cos(q0 + C9))


def trunk_gas_spring_length(q2: FloatOrArray) -> FloatOrArray:
    """Length of the trunk's gas spring from q2 [m]."""
    return np.sqrt(GS2_A + GS2_B * np.cos(q2 - GS2_OFFSET))


def ankle_from_gas_spring(x: FloatOrArray) -> FloatOrArray:
    """Inverse of ``leg_gas_spring_length``; NaN where no angle gives that length."""
    arg = (np.square(x) - GS1_A) / GS1_B
    return np.where(np.abs(arg) <= 1.0, np.arccos(np.clip(arg, -1.0, 1.0)), np.nan) - C9


def hip_from_gas_spring(x: FloatOrArray) -> FloatOrArray:
    """Inverse of ``trunk_gas_spring_length``; NaN where no angle gives that length."""
    arg = (np.square(x) - GS2_A) / GS2_B
    return np.where(np.abs(arg) <= 1.0, np.arccos(np.clip(arg, -1.0, 1.0)), np.nan) + GS2_OFFSET


def unwrap_calliper(reading: FloatOrArray) -> FloatOrArray:
    """Undo the 16-bit wrap of a calliper reading: below 0.1 m add 0.65536 m."""
    return np.where(np.asarray(reading) < CALLIPER_WRAPPED_BELOW, np.asarray(reading) + CALLIPER_WRAP,
                    reading)


def calliper_values(q0: float, q2: float, offsets: tuple[float, float] | np.ndarray) -> np.ndarray:
    """What the I/O board's ``caliphers`` port reports at (q0, q2), for a simulator.

    The two callipers are wired swapped: values = [trunk, leg]. ``offsets`` are
    InitCalipherToSpindle's ``offset_caliphers``, one per value in that same channel
    order: gas-spring length = value + offset. Each value wraps at 0.65536 m.
    """
    trunk = (float(trunk_gas_spring_length(q2)) - offsets[0]) % CALLIPER_WRAP
    leg = (float(leg_gas_spring_length(q0)) - offsets[1]) % CALLIPER_WRAP
    return np.array([trunk, leg])


def gas_springs_from_callipers(values: np.ndarray, offsets: np.ndarray) -> tuple[float, float]:
    """(leg, trunk) gas-spring lengths from the board's two calliper values [trunk, leg]:
    wrap undone, then ``offsets[i]`` added to ``values[i]``."""
    # unwrap_calliper on floats (a numpy call per scalar costs a microsecond)
    x = [_unwrapped(float(values[i])) + float(offsets[i]) for i in (0, 1)]
    return x[1], x[0]


def _unwrapped(reading: float) -> float:
    """``unwrap_calliper`` of one float."""
    return reading + CALLIPER_WRAP if reading < CALLIPER_WRAPPED_BELOW else reading


def trunk_screw_angle(l2: FloatOrArray) -> FloatOrArray:
    """Angle th between trunk lead screw and trunk (the force's lever); NaN outside the
    geometry (|cos th| > 1)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        arg = (np.square(l2) - TH_A) / (2.0 * D_LS2 * np.asarray(l2, dtype=float))
    return np.where(np.abs(arg) <= 1.0, np.arccos(np.clip(arg, -1.0, 1.0)), np.nan)


# -- the same relations on one float ------------------------------------------------------
# The components convert one sample per tick, and numpy costs about a microsecond a call
# on a scalar (np.clip several): these use ``math`` with numpy's operations in the same
# order. Where the C library and numpy's SIMD kernels agree, the bits are numpy's; where
# they do not (numpy's AVX-512 arccos differs from libm's in the last bit for about 9 % of
# inputs), the results are within a few ulp (tests/sergio/custom/test_torso_kinematics.py
# checks both). They take and return Python floats; NaN propagates as in numpy.

def _clip(x: float, lo: float, hi: float) -> float:
    """``np.clip`` of one float (lo < hi, neither zero): NaN stays NaN."""
    return lo if x < lo else hi if x > hi else x


def _cos(x: float) -> float:
    """``np.cos`` of one float: NaN for +-inf, where ``math.cos`` raises."""
    try:
        return math.cos(x)
    except ValueError:
        return math.nan


def _acos_or_nan(arg: float) -> float:
    """``np.where(np.abs(arg) <= 1, np.arccos(np.clip(arg, -1, 1)), np.nan)`` of one float."""
    return math.acos(arg) if abs(arg) <= 1.0 else math.nan


def scalar_clamp_angles(q0: float, q2: float) -> tuple[float, float]:
    """``clamp_angles`` of floats."""
    return _clip(q0, Q0_MIN, Q0_MAX), _clip(q2, Q2_MIN, Q2_MAX)


def scalar_spindle_lengths(q0: float, q2: float) -> tuple[float, float]:
    """``spindle_lengths`` of floats (the square roots' arguments stay above 0.03)."""
    q0, q2 = _clip(q0, Q0_MIN, Q0_MAX), _clip(q2, Q2_MIN, Q2_MAX)
    return math.sqrt(C1 + C2 * math.cos(q0 + C3)), math.sqrt(C4 + C5 * math.cos(q2 - C6))


def scalar_knee_angle(q0: float) -> float:
    """``knee_angle`` of a float (x1_sq stays above 0.06)."""
    x1_sq = C7 - C8 * _cos(q0 + C9)
    x1 = math.sqrt(x1_sq)
    x2 = math.acos(_clip((C10 - x1_sq) / (C11 * x1), -1.0, 1.0))
    x3 = math.acos(_clip((C12 - x1_sq) / (C13 * x1), -1.0, 1.0))
    return C14 - x2 - x3


def scalar_joint_angles(l1: float, l2: float) -> tuple[float, float, float]:
    """``joint_angles`` of floats."""
    q0 = math.acos(_clip((l1 * l1 - C1) / C2, -1.0, 1.0)) - C3
    q2 = math.acos(_clip((l2 * l2 - C4) / C5, -1.0, 1.0)) + C6
    return q0, scalar_knee_angle(q0), q2


def scalar_ankle_from_gas_spring(x: float) -> float:
    """``ankle_from_gas_spring`` of a float."""
    return _acos_or_nan((x * x - GS1_A) / GS1_B) - C9


def scalar_hip_from_gas_spring(x: float) -> float:
    """``hip_from_gas_spring`` of a float."""
    return _acos_or_nan((x * x - GS2_A) / GS2_B) + GS2_OFFSET


def scalar_trunk_screw_angle(l2: float) -> float:
    """``trunk_screw_angle`` of a float (NaN at l2 = 0, where numpy divides by zero)."""
    den = 2.0 * D_LS2 * l2
    if den == 0.0:
        return math.nan
    return _acos_or_nan((l2 * l2 - TH_A) / den)
