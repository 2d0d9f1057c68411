"""SERGIOCUSTOM::TorsoFeedForward: trunk gravity and friction feedforward in volts."""
import logging
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from budget import examples

from deployer.core import State
from deployer.core.errors import PropertyTypeError
from deployer.testing import Harness
from swapped_math import math_off_by, numpy_math
from sergio.custom import torso_feed_forward as ff
from sergio.custom import torso_kinematics as tk
from sergio.custom.torso_feed_forward import TorsoFeedForward, _sign, trunk_force

REF = np.array([0.33, 0.41])


def by_hand(l1: float, l2: float, v2: float, m_arms: float) -> float:
    """The contract's formula, written out independently of the component."""
    q0 = math.acos((l1 ** 2 - 0.150052) / -0.115090) - 0.614223
    q2 = math.acos((l2 ** 2 - 0.174737) / -0.064849) + 0.205912
    x1_sq = 0.171033 - 0.107369 * math.cos(q0 + 0.756629)
    x1 = math.sqrt(x1_sq)
    q1 = 2.913677 - math.acos((-0.133132 - x1_sq) / (-0.779956 * x1)) \
        - math.acos((0.132722 - x1_sq) / (-0.155586 * x1))
    th = math.acos((l2 ** 2 - 0.1623) / (2 * 0.079 * l2))
    sign = (v2 > 0) - (v2 < 0)
    force = (2.7955 + 0.47 * m_arms) * 124.19 * math.cos(q2 + q0 - q1) / math.sin(th) \
        + 91.9194 + 394.8329 * sign
    return force * 0.00025156


@pytest.mark.parametrize("v2, m_arms, golden", [(0.01, 10.0, 0.242758), (0.0, 0.0, 0.067994),
                                                (-0.004, 0.0, -0.031330)])
def test_trunk_feedforward_against_a_hand_computation(v2, m_arms, golden):
    h = Harness(TorsoFeedForward, {"mass_arms": m_arms})
    h.feed("vel_in", np.array([0.0, v2]))
    h.feed("ref_in", REF)
    h.step()
    out = h.output("ffw_out")
    assert out[0] == 0.0  # legs: no feedforward
    assert out[1] == pytest.approx(by_hand(*REF, v2, m_arms), rel=1e-12)
    assert out[1] == pytest.approx(golden, abs=1e-6)


def test_without_velocity_the_friction_term_is_off():
    h = Harness(TorsoFeedForward, start=False)
    h.comp.vel_in.disconnect()
    assert h.comp.start()
    h.feed("ref_in", REF)
    h.step()
    assert h.output("ffw_out")[1] == pytest.approx(by_hand(*REF, 0.0, 0.0))


def test_runs_on_ref_in_only():
    h = Harness(TorsoFeedForward)
    h.feed("vel_in", np.array([0.0, 0.01]))
    h.step(3)
    assert h.outputs("ffw_out") == []


def test_bad_references_give_a_nan_trunk_feedforward_logged_once(caplog):
    """Never silent: NaN, inf (which the formulas would clip to a valid-looking angle)
    and a reference outside the trunk's geometry give NaN on the trunk (said once per
    cause); the legs stay 0."""
    h = Harness(TorsoFeedForward)
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for ref in ([0.33, math.nan], [math.inf, 0.41], [0.33, 0.30]):  # 0.30 m: no such trunk geometry
            h.feed("ref_in", np.array(ref))
            h.step()
        h.feed("vel_in", np.array([0.0, math.inf]))
        h.feed("ref_in", REF)
        h.step()
    outs = h.outputs("ffw_out")
    assert len(outs) == 4 and all(o[0] == 0.0 and np.isnan(o[1]) for o in outs)
    msgs = [r.getMessage() for r in caplog.records]
    assert len(msgs) == 2
    assert msgs[0].startswith("uut: ref_in [0.33, nan] or vel_in v2 = 0.0 is not finite; the trunk "
                              "feedforward is NaN")
    assert msgs[1].startswith("uut: trunk spindle reference 0.3 m is outside the lead screw's geometry")


def test_sizes_are_data_a_short_velocity_reads_zero(caplog):
    h = Harness(TorsoFeedForward)
    h.feed("vel_in", np.array([0.01]))  # v2 reads 0
    h.feed("ref_in", REF)
    h.step()
    assert h.output("ffw_out")[1] == pytest.approx(by_hand(*REF, 0.0, 0.0), rel=1e-12)
    assert any(r.getMessage().startswith("uut: input vel_in received 1 values where 2 are expected")
               for r in caplog.records)


def test_mass_arms_may_change_while_running_a_bad_value_is_refused_and_the_old_one_kept():
    h = Harness(TorsoFeedForward, {"mass_arms": 10.0})
    for bad, words in ((-1.0, "mass_arms = -1 must be at least 0"),
                       (math.nan, "mass_arms = nan is not a finite number")):
        with pytest.raises(PropertyTypeError, match=re.escape(f"uut.{words}: refused while uut runs; "
                                                              "it stays 10.0")):
            h.comp.property("mass_arms").set(bad)
    h.feed("ref_in", REF)
    h.step()
    assert h.output("ffw_out")[1] == pytest.approx(by_hand(*REF, 0.0, 10.0), rel=1e-12)
    h.comp.property("mass_arms").set(0.0)
    h.feed("ref_in", REF)
    h.step()
    assert h.output("ffw_out")[1] == pytest.approx(by_hand(*REF, 0.0, 0.0), rel=1e-12)


def test_stop_writes_zero():
    h = Harness(TorsoFeedForward)
    h.feed("ref_in", REF)
    h.step()
    h.comp.stop()
    np.testing.assert_array_equal(h.output("ffw_out"), [0.0, 0.0])


def test_negative_mass_and_missing_reference_refuse_start():
    h = Harness(TorsoFeedForward, {"mass_arms": -2.0})
    assert not h.started and h.comp.state == State.Stopped
    assert h.comp.last_error == "uut: property mass_arms = -2 must be at least 0"
    h = Harness(TorsoFeedForward, start=False)
    h.comp.ref_in.disconnect()
    assert not h.comp.start()
    assert "ref_in" in h.comp.last_error


def _numpy_trunk_force(l1, l2, v2, mass_arms, m=math):
    """trunk_force as it was written on numpy scalars, the reference for the float version
    (``m``: the module whose sin and cos it takes)."""
    q0, q1, q2 = tk.joint_angles(l1, l2)
    sin_th = m.sin(float(tk.trunk_screw_angle(l2)))
    if not sin_th > 1e-9:
        return math.nan
    gravity = (ff.TRUNK_MASS_TERM + ff.ARMS_MASS_FACTOR * mass_arms) * ff.GRAVITY_TO_FORCE \
        * m.cos(q2 + q0 - q1) / sin_th
    return gravity + ff.FORCE_OFFSET + ff.COULOMB_FORCE * float(np.sign(v2))


@given(l1=st.floats(0.2, 0.5), l2=st.one_of(st.floats(0.3, 0.5), st.floats(allow_nan=True)),
       v2=st.one_of(st.sampled_from([0.0, -0.0, 1e-300, -1e-300]), st.floats(-1.0, 1.0)),
       m=st.floats(0.0, 20.0))
@settings(max_examples=examples(300), deadline=None)
def test_trunk_force_on_floats_does_the_numpy_operations(l1, l2, v2, m):
    """With numpy's sin, cos and arccos in both (one implementation, one process: exact
    is right), the float version gives the numpy version's bits: the same operations in
    the same order, the geometry's NaN and the guard on sin(th) included."""
    with numpy_math(tk, ff) as ns:
        want = _numpy_trunk_force(l1, l2, v2, m, ns)
        got = trunk_force(l1, l2, v2, m)
    assert (math.isnan(got) and math.isnan(want)) or np.float64(got).tobytes() == np.float64(want).tobytes()


# With math's functions (what runs) against the numpy version: numpy's AVX-512 arccos
# and the C library's differ in the last bit for ~9 % of inputs, so a tolerance, absolute
# because cos(q2 + q0 - q1) may cross zero and the offsets then cancel the gravity (the
# relative difference reaches 3e-10 there). Over the robot's spindle ranges th stays in
# [0.88, 1.69] rad, the gravity term changes by under 2000 N per rad of q2 + q0 - q1, and
# the angles agree within 1e-13 rad each (test_torso_kinematics.py): <= 6e-10 N, so 1e-9
# N (2.5e-13 V at the output). Measured over 1e5 draws: 3e-12 N with this machine's
# libraries, 9e-12 N with math's results pushed 4 ulp off (run so here too). A wrong constant is
# >= 1e-4 N. Near the ends of the geometry sin(th) -> 0 magnifies any last-bit difference
# without bound; the exact test above covers those inputs.
@given(l1=st.floats(0.259, 0.360), l2=st.floats(0.394, 0.456), v2=st.floats(-1.0, 1.0),
       m=st.floats(0.0, 20.0))
@settings(max_examples=examples(200), deadline=None)
@pytest.mark.parametrize("ulps", [0, 4, -4])
def test_trunk_force_on_floats_agrees_with_numpy(ulps, l1, l2, v2, m):
    with np.errstate(all="ignore"):
        want = _numpy_trunk_force(l1, l2, v2, m)
    with math_off_by(ulps, tk, ff):
        got = trunk_force(l1, l2, v2, m)
    assert got == pytest.approx(want, rel=0.0, abs=1e-9)


def test_sign_is_numpys():
    # comparisons only, no rounding: the same bits on every CPU
    for v in (0.0, -0.0, 2.0, -2.0, 1e-320, -1e-320, math.inf, -math.inf):
        assert np.float64(_sign(v)).tobytes() == np.float64(np.sign(v)).tobytes()
    assert math.isnan(_sign(math.nan))
