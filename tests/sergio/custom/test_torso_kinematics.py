"""sergio.custom.torso_kinematics: the torso's angle <-> length relations."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from budget import examples

from swapped_math import math_off_by, numpy_math
from sergio.custom import torso_kinematics as tk

Q0 = np.linspace(tk.Q0_MIN, tk.Q0_MAX, 201)
Q2 = np.linspace(tk.Q2_MIN, tk.Q2_MAX, 201)
# the spindle limits of SERGIO's torso script (tue-interfaces.md)
L_MIN, L_MAX = (0.259, 0.360), (0.394, 0.456)


def test_constants_are_the_robots():
    assert (tk.C1, tk.C2, tk.C3, tk.C4, tk.C5, tk.C6, tk.C7) == (
        0.150052, -0.115090, 0.614223, 0.174737, -0.064849, 0.205912, 0.171033)
    assert (tk.C8, tk.C9, tk.C10, tk.C11, tk.C12, tk.C13, tk.C14) == (
        0.107369, 0.756629, -0.133132, -0.779956, 0.132722, -0.155586, 2.913677)
    assert (tk.Q0_MIN, tk.Q0_MAX, tk.Q2_MIN, tk.Q2_MAX) == (-0.614223, 2.527369, 0.205912, 3.347504)


def test_spindle_lengths_match_the_formulas():
    for q0, q2 in [(0.3, 1.2), (0.9, 2.0), (-0.2, 0.5)]:
        l1, l2 = tk.spindle_lengths(q0, q2)
        assert l1 == pytest.approx(math.sqrt(0.150052 - 0.115090 * math.cos(q0 + 0.614223)))
        assert l2 == pytest.approx(math.sqrt(0.174737 - 0.064849 * math.cos(q2 - 0.205912)))


def test_forward_inverse_round_trip_over_the_joint_range():
    l1, l2 = tk.spindle_lengths(Q0, Q2)
    np.testing.assert_allclose(tk.ankle_angle(l1), Q0, atol=1e-7)
    np.testing.assert_allclose(tk.hip_angle(l2), Q2, atol=1e-7)
    L1 = np.linspace(tk.L1_MIN, tk.L1_MAX, 201)
    L2 = np.linspace(tk.L2_MIN, tk.L2_MAX, 201)
    np.testing.assert_allclose(tk.spindle_lengths(tk.ankle_angle(L1), tk.hip_angle(L2)), [L1, L2], atol=1e-12)


def test_the_robots_spindle_limits_lie_inside_the_geometry():
    assert tk.L1_MIN < L_MIN[0] < L_MAX[0] < tk.L1_MAX
    assert tk.L2_MIN < L_MIN[1] < L_MAX[1] < tk.L2_MAX


def test_angles_are_clamped_and_lengths_saturate():
    assert tk.leg_spindle_length(-5.0) == tk.leg_spindle_length(tk.Q0_MIN)
    assert tk.trunk_spindle_length(9.0) == tk.trunk_spindle_length(tk.Q2_MAX)
    assert tk.leg_spindle_length(tk.Q0_MIN) == pytest.approx(math.sqrt(tk.C1 + tk.C2))
    assert tk.ankle_angle(0.01) == pytest.approx(tk.Q0_MIN)
    assert tk.hip_angle(1.0) == pytest.approx(tk.Q2_MAX)


def test_knee_is_about_twice_the_ankle_over_the_working_range():
    q0 = tk.ankle_angle(np.linspace(L_MIN[0], L_MAX[0], 50))
    q1 = tk.knee_angle(q0)
    ratio = np.diff(q1) / np.diff(q0)
    assert np.all(ratio > 1.5) and np.all(ratio < 3.0)  # thesis 3.6.1: about 1 : 2
    x1_sq = 0.171033 - 0.107369 * np.cos(q0 + 0.756629)
    x1 = np.sqrt(x1_sq)
    by_hand = 2.913677 - np.arccos((-0.133132 - x1_sq) / (-0.779956 * x1)) \
        - np.arccos((0.132722 - x1_sq) / (-0.155586 * x1))
    np.testing.assert_allclose(q1, by_hand, rtol=1e-12)


def test_knee_stays_finite_outside_the_four_bar_range():
    assert np.all(np.isfinite(tk.knee_angle(Q0)))


def test_gas_spring_round_trip_and_impossible_lengths():
    q0 = Q0[Q0 <= math.pi - tk.C9]  # where the gas spring's cosine argument spans [0, pi]
    q2 = Q2[Q2 >= tk.GS2_OFFSET]
    np.testing.assert_allclose(tk.ankle_from_gas_spring(tk.leg_gas_spring_length(q0)), q0, atol=1e-7)
    np.testing.assert_allclose(tk.hip_from_gas_spring(tk.trunk_gas_spring_length(q2)), q2, atol=1e-7)
    assert math.isnan(tk.ankle_from_gas_spring(0.9)) and math.isnan(tk.hip_from_gas_spring(0.1))


@given(q0=st.floats(0.15, 1.0), q2=st.floats(1.0, 2.3))
@settings(max_examples=examples(60), deadline=None)
def test_calliper_values_round_trip(q0, q2):
    offsets = np.array([-0.22986, -0.22312])  # SERGIO's, board order (trunk, leg)
    values = tk.calliper_values(q0, q2, offsets)
    assert np.all((values >= 0) & (values < tk.CALLIPER_WRAP))
    x_leg, x_trunk = tk.gas_springs_from_callipers(values, offsets)
    assert tk.ankle_from_gas_spring(x_leg) == pytest.approx(q0, abs=1e-9)
    assert tk.hip_from_gas_spring(x_trunk) == pytest.approx(q2, abs=1e-9)


def test_calliper_wrap_and_swap():
    assert tk.unwrap_calliper(0.05) == pytest.approx(0.05 + 0.65536)
    assert tk.unwrap_calliper(0.1) == 0.1
    # values come [trunk, leg], each with its own offset
    x_leg, x_trunk = tk.gas_springs_from_callipers(np.array([0.6, 0.02]), np.array([-0.2, -0.3]))
    assert x_leg == pytest.approx(0.02 + 0.65536 - 0.3) and x_trunk == pytest.approx(0.6 - 0.2)


# -- the float versions against the numpy versions ----------------------------------------
# The components convert one sample per tick with tk.scalar_* (math on floats), the
# simulator and the tools with the numpy versions. Two properties, tested apart:
# 1. the float versions do the numpy versions' operations in the same order, clamps, NaN
#    and signed zeros included: with numpy's own cos/arccos put in for math's
#    (swapped_math.numpy_math), the bits are the same. Exact is right here: one
#    implementation of every function, in one process, whatever the CPU.
# 2. with math's functions, what actually runs, the results agree within a tolerance:
#    numpy's SIMD arccos (AVX-512) and the C library's differ in the last bit for ~9 % of
#    inputs, and glibc's FMA and non-FMA variants of cos/acos for a few in 10 000. Run
#    with math's results also pushed 4 ulp either way (swapped_math.math_off_by), as
#    another machine's library might give them.
def _same(a, b) -> bool:
    """Equal bits, or both NaN (the components never pass a NaN on)."""
    a, b = float(a), float(b)
    return (math.isnan(a) and math.isnan(b)) or np.float64(a).tobytes() == np.float64(b).tobytes()


EDGES = [0.0, -0.0, 1e-320, -1e-320, 1e-9, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 1.0, -1.0, 3.0, 1e200,
         -1e200, math.inf, -math.inf, math.nan, tk.Q0_MIN, tk.Q0_MAX, tk.Q2_MIN, tk.Q2_MAX,
         tk.L1_MIN, tk.L1_MAX, tk.L2_MIN, tk.L2_MAX]
SCALARS = [
    (lambda x: tk.scalar_clamp_angles(x, x), lambda x: tk.clamp_angles(x, x)),
    (lambda x: tk.scalar_spindle_lengths(x, x), lambda x: tk.spindle_lengths(x, x)),
    (lambda x: tk.scalar_joint_angles(x, x), lambda x: tk.joint_angles(x, x)),
    (lambda x: (tk.scalar_knee_angle(x),), lambda x: (tk.knee_angle(x),)),
    (lambda x: (tk.scalar_ankle_from_gas_spring(x),), lambda x: (tk.ankle_from_gas_spring(x),)),
    (lambda x: (tk.scalar_hip_from_gas_spring(x),), lambda x: (tk.hip_from_gas_spring(x),)),
    (lambda x: (tk.scalar_trunk_screw_angle(x),), lambda x: (tk.trunk_screw_angle(x),)),
]


def _check_same_operations(xs) -> None:
    with numpy_math(tk):
        for fast, ref in SCALARS:
            for x in xs:
                got, want = fast(float(x)), ref(float(x))
                assert all(_same(g, w) for g, w in zip(got, want, strict=True)), (x, got, want)


def test_float_versions_do_numpys_operations_at_the_edges():
    _check_same_operations(EDGES)


def test_float_versions_do_numpys_operations_over_the_ranges():
    rng = np.random.default_rng(5)
    _check_same_operations(np.concatenate([rng.uniform(-1.0, 4.0, 3000), rng.uniform(0.2, 0.5, 3000),
                                           rng.normal(0.0, 100.0, 500)]))


@given(x=st.floats(allow_nan=True, allow_infinity=True))
@settings(max_examples=examples(300), deadline=None)
def test_float_versions_do_numpys_operations_on_any_float(x):
    _check_same_operations([x])


def test_the_math_swaps_hold_only_inside():
    with numpy_math(tk) as ns:
        assert tk.math is ns and ns.acos(0.3) == float(np.arccos(0.3)) and ns.sqrt is math.sqrt
    with math_off_by(-2, tk) as ns:
        assert ns.acos(0.3) == math.nextafter(math.nextafter(math.acos(0.3), 0.0), 0.0)
    assert tk.math is math


# Tolerances with math's functions (each library is within a few ulp of the exact value;
# numpy's AVX-512 arccos and glibc's acos measured 1 ulp apart). Lengths, l = sqrt(c1 +
# c2 cos(.)) with c1 + c2 cos >= 0.035 m^2: a cos a few ulp off moves l by ~1e-15
# relative, so rel 1e-14. Angles near zero (q0 = acos(.) - C3) make a relative bound
# meaningless: absolute, in rad. Each arccos is within ~2e-15 rad (4 ulp of pi) and the
# knee chains cos, sqrt and two arccos with a gain of about 2 (thesis 3.6.1): 1e-13 rad.
# Measured over this test's inputs: 1.6e-15 rad and 0 for the lengths with this machine's
# libraries, 9e-15 rad and 1.3e-15 relative with math's results pushed 4 ulp off.
# A real mistake (a constant's sixth digit, a clamp) is >= 1e-7.
LENGTH_RTOL, ANGLE_ATOL = 1e-14, 1e-13
# The robot's working range: the spindle limits of its torso script (L_MIN, L_MAX). Outside
# the four-bar's range the arccos arguments cross +-1, where acos has an infinite slope and
# a last-bit difference upstream (a cos) grows to ~1e-8 rad; there the clamps are what
# counts, and 1. above checks those exactly.
L1_WORK, L2_WORK = np.linspace(L_MIN[0], L_MAX[0], 401), np.linspace(L_MIN[1], L_MAX[1], 401)
Q0_WORK, Q2_WORK = tk.ankle_angle(L1_WORK), tk.hip_angle(L2_WORK)


def _close(atol: float = 0.0, rtol: float = 0.0):
    """A comparison: NaN where the other is NaN and an infinity exactly (the discrete
    outcomes), any other value within ``atol + rtol * |want|``."""
    def close(got, want) -> bool:
        got, want = float(got), float(want)
        if math.isnan(got) or math.isnan(want) or math.isinf(want):
            return _same(got, want)
        return abs(got - want) <= atol + rtol * abs(want)
    return close


@pytest.mark.parametrize("ulps", [0, 4, -4])
def test_float_versions_with_maths_functions_agree_with_numpy(ulps):
    rng = np.random.default_rng(6)
    lengths = [(float(a), float(b)) for a, b in zip(rng.permutation(L1_WORK), rng.permutation(L2_WORK))]
    angles = [(float(a), float(b)) for a, b in zip(rng.permutation(Q0_WORK), rng.permutation(Q2_WORK))]
    edges = [(x, x) for x in EDGES]
    angle, length = _close(atol=ANGLE_ATOL), _close(rtol=LENGTH_RTOL)
    # the clamps compute nothing (comparisons only, the same on every CPU): bit for bit
    cases = [(tk.scalar_clamp_angles, tk.clamp_angles, angles + edges, _same),
             (tk.scalar_spindle_lengths, tk.spindle_lengths, angles + edges, length),
             (tk.scalar_joint_angles, tk.joint_angles, lengths + edges, angle)]
    one = [(x,) for x in EDGES]
    for f, g, xs in [(tk.scalar_knee_angle, tk.knee_angle, Q0_WORK),
                     (tk.scalar_ankle_from_gas_spring, tk.ankle_from_gas_spring,
                      tk.leg_gas_spring_length(Q0_WORK)),
                     (tk.scalar_hip_from_gas_spring, tk.hip_from_gas_spring,
                      tk.trunk_gas_spring_length(Q2_WORK)),
                     (tk.scalar_trunk_screw_angle, tk.trunk_screw_angle, L2_WORK)]:
        cases.append((lambda x, f=f: (f(x),), lambda x, g=g: (g(x),), [(float(x),) for x in xs] + one, angle))
    with np.errstate(all="ignore"), math_off_by(ulps, tk):
        for fast, ref, args, same in cases:
            for a in args:
                got, want = fast(*a), ref(*a)
                assert all(same(g, w) for g, w in zip(got, want, strict=True)), (fast, a, got, want)
