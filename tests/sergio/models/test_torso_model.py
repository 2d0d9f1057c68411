"""Torso: geometry, the identified gravity and friction through the screws, brakes, end stops, callipers."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from budget import examples

from sergio.models import torso_geometry as geo
from sergio.models.torso import Torso

G = 9.81
LEAD = 0.002
RATIO = np.array([2.5, 13.0 / 3.0])
GAIN = RATIO * 2 * math.pi / LEAD             # motor rad per metre of spindle
NO_FRICTION = {"identified.coulomb": [0.0, 0.0], "identified.direction": [0.0, 0.0],
               "identified.proportional": [0.0, 0.0]}
POSES = [(0.26, 0.40), (0.30, 0.37), (0.35, 0.43), (0.39, 0.45)]


# ------------------------------------------------------------------ hand computation
def knee_by_hand(q0: float) -> float:
    """q1 from the real robot's ConversionSpindleAngle formulas (tue-interfaces)."""
    x1_sq = 0.171033 - 0.107369 * math.cos(q0 + 0.756629)
    x1 = math.sqrt(x1_sq)
    x2 = math.acos((-0.133132 - x1_sq) / (-0.779956 * x1))
    x3 = math.acos((0.132722 - x1_sq) / (-0.155586 * x1))
    return 2.913677 - x2 - x3


def angles_by_hand(l1: float, l2: float) -> tuple[float, float, float]:
    q0 = math.acos((l1**2 - 0.150052) / -0.115090) - 0.614223
    q2 = math.acos((l2**2 - 0.174737) / -0.064849) + 0.205912
    return q0, knee_by_hand(q0), q2


def holding_torque_by_hand(l1: float, l2: float, p1: float, p2: float, p3: float,
                           offset: float) -> tuple[float, float]:
    """Thesis eq. 3.36/3.37 at the joints, then eq. 3.28's lever d_ls sin(theta_ls) and the
    screw/gearbox to the motor: tau_m = Q / (r_g (2 pi / lead) d_ls sin(theta_ls))."""
    q0, q1, q2 = angles_by_hand(l1, l2)
    eps = 1e-6
    dq1 = (knee_by_hand(q0 + eps) - knee_by_hand(q0 - eps)) / (2 * eps)
    trunk = q2 - q1 + q0 + offset
    g1 = G * (p1 * math.cos(q0) + p2 * math.cos(q1 - q0) * (dq1 - 1) + p3 * math.cos(trunk) * (1 - dq1))
    g2 = G * p3 * math.cos(trunk)
    # trunk: TorsoFeedForward's lead-screw angle; legs: cosine rule of eq. B.5 with
    # AE = d_ls1 (table B.1) and AC from the spindle constants (C2 = -2 AC AE)
    th2 = math.acos((l2**2 - 0.1623) / (2 * 0.079 * l2))
    ae = 0.3509
    ac = 0.115090 / (2 * ae)
    th1 = math.acos((l1**2 + ae**2 - ac**2) / (2 * l1 * ae))
    return g1 / (GAIN[0] * ae * math.sin(th1)), g2 / (GAIN[1] * 0.079 * math.sin(th2))


def run(torso: Torso, seconds: float, torques=None, dt: float = 1e-3) -> None:
    if torques is not None:
        torso.set_motor_torques(np.asarray(torques, dtype=float))
    for _ in range(int(round(seconds / dt))):
        torso.step(dt)


# ------------------------------------------------------------------ geometry
@settings(max_examples=examples(40), deadline=None)
@given(st.floats(0.251, 0.397), st.floats(0.357, 0.459))
def test_geometry_round_trip_and_derivatives(l1, l2):
    q0, q2 = geo.ankle(l1), geo.hip(l2)
    assert geo.leg_spindle(q0) == pytest.approx(l1, abs=1e-12)
    assert geo.trunk_spindle(q2) == pytest.approx(l2, abs=1e-12)
    q0h, q1h, q2h = angles_by_hand(l1, l2)
    assert (q0, geo.knee(q0)[0], q2) == pytest.approx((q0h, q1h, q2h), abs=1e-9)
    eps = 1e-6
    assert geo.leg_lever(q0) == pytest.approx((geo.leg_spindle(q0 + eps) - geo.leg_spindle(q0 - eps)) / (2 * eps), rel=1e-6)
    assert geo.trunk_lever(q2) == pytest.approx((geo.trunk_spindle(q2 + eps) - geo.trunk_spindle(q2 - eps)) / (2 * eps), rel=1e-6)
    dq1 = (geo.knee(q0 + eps)[0] - geo.knee(q0 - eps)[0]) / (2 * eps)
    assert geo.knee(q0)[1] == pytest.approx(dq1, rel=1e-5)
    assert 1.5 < geo.knee(q0)[1] < 3.0                 # knee ~ 2x the ankle (thesis 3.6.1)
    for fn, q in ((geo.leg_gas_spring, q0), (geo.trunk_gas_spring, q2)):
        assert fn(q)[1] == pytest.approx((fn(q + eps)[0] - fn(q - eps)[0]) / (2 * eps), rel=1e-5)
    fast = geo.levers_and_knee(l1, l2)
    assert fast == pytest.approx((q0, q2, geo.leg_lever(q0), geo.trunk_lever(q2), *geo.knee(q0)), rel=1e-12)


def test_geometry_agrees_with_the_components_copy():
    tk = pytest.importorskip("sergio.custom.torso_kinematics")
    l1, l2 = np.linspace(0.251, 0.397, 7), np.linspace(0.357, 0.459, 7)
    q0, q2 = geo.ankle(l1), geo.hip(l2)
    assert tk.ankle_angle(l1) == pytest.approx(q0, abs=1e-12)
    assert tk.hip_angle(l2) == pytest.approx(q2, abs=1e-12)
    assert tk.knee_angle(q0) == pytest.approx(geo.knee(q0)[0], abs=1e-12)
    assert tk.leg_gas_spring_length(q0) == pytest.approx(geo.leg_gas_spring(q0)[0], abs=1e-12)
    assert tk.trunk_gas_spring_length(q2) == pytest.approx(geo.trunk_gas_spring(q2)[0], abs=1e-12)


# ------------------------------------------------------------------ gravity through the screws
@pytest.mark.parametrize("l1,l2", POSES)
def test_static_holding_torque_equals_the_identified_gravity_model(l1, l2):
    t = Torso()
    expected = holding_torque_by_hand(l1, l2, 6.5754, 4.3237, 2.47, math.radians(2.0))
    assert t.load_torques(np.array([l1, l2])) == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("l1,l2", POSES)
def test_design_model_uses_mid_link_masses_without_friction(l1, l2):
    t = Torso(overrides={"model": "design"})
    # thesis 3.33-3.35 with m = 3.5, 5, 10 kg at the link middles
    p1, p2, p3 = 0.195 * 3.5 + 0.39 * 15.0, 0.20575 * 5.0 + 0.4115 * 10.0, 0.235 * 10.0
    assert t.P == pytest.approx([p1, p2, p3])
    expected = holding_torque_by_hand(l1, l2, p1, p2, p3, 0.0)
    assert t.load_torques(np.array([l1, l2])) == pytest.approx(expected, rel=2e-3)
    assert t.friction_levels(np.ones(2)) == (pytest.approx([0.0, 0.0]), pytest.approx([0.0, 0.0]))


def test_trunk_mapping_matches_the_real_torso_feedforward():
    """SERGIOCUSTOM::TorsoFeedForward computes the trunk's screw force as
    (2.7955 + 0.47 m_arms) 124.19 cos(q2 + q0 - q1) / sin(th) (+ friction) and outputs
    F * 0.00025156 V; through 10 A/V and 0.0292 Nm/A that is a motor torque."""
    t = Torso(overrides={"identified.P3": 2.7955, "identified.trunk_com_offset": 0.0, "arms.mass": 10.0})
    for l1, l2 in POSES:
        q0, q1, q2 = angles_by_hand(l1, l2)
        th = math.acos((l2**2 - 0.1623) / (2 * 0.079 * l2))
        force = (2.7955 + 0.47 * 10.0) * 124.19 * math.cos(q2 + q0 - q1) / math.sin(th)
        motor = force * 0.00025156 * 10.0 * 0.0292
        assert t.load_torques(np.array([l1, l2]))[1] == pytest.approx(motor, rel=3e-3)


def test_drive_force_range_matches_the_thesis():
    """Thesis 3.5.1: at 0.101 Nm the drives push +-793 N (legs) and +-1375 N (trunk)."""
    assert 0.101 * GAIN == pytest.approx([793.0, 1375.0], rel=2e-3)
    t = Torso()
    t.set_brakes([False, False])
    run(t, 0.01)
    assert t.motor_angles() == pytest.approx(GAIN * (t.truth()["spindle_lengths"] - t.l0))


def test_holding_the_load_torque_keeps_the_pose_and_more_or_less_moves_it():
    base = Torso(overrides=NO_FRICTION)
    hold = base.load_torques(base.l)
    for scale, direction in ((1.0, 0), (1.03, 1), (0.97, -1)):
        t = Torso(overrides=NO_FRICTION)
        t.set_brakes([False, False])
        run(t, 0.3, scale * hold)
        moved = t.truth()["spindle_lengths"] - t.l0
        if direction == 0:
            assert np.abs(moved).max() < 1e-9
        else:
            assert np.all(np.sign(moved) == direction) and np.all(np.abs(moved) > 1e-6)


# ------------------------------------------------------------------ friction
def test_identified_friction_levels():
    t = Torso()
    load = t.load_torques(t.l)
    up, down = t.friction_levels(load)
    assert up == pytest.approx([0.0075 + 0.2881 * abs(load[0]), 0.0291 + 0.0096])
    assert down == pytest.approx([0.0075 + 0.2881 * abs(load[0]), 0.0291 - 0.0096])


@pytest.mark.parametrize("fraction,moves", [(0.9, False), (1.1, True)])
def test_static_friction_band_holds_until_its_level(fraction, moves):
    probe = Torso()
    load = probe.load_torques(probe.l)
    up, down = probe.friction_levels(load)
    for sign, level in ((1, up), (-1, down)):
        t = Torso()
        t.set_brakes([False, False])
        run(t, 0.2, load + sign * fraction * level)
        moved = t.truth()["spindle_lengths"] - t.l0
        if moves:
            assert np.all(sign * moved > 1e-6)
        else:
            assert np.abs(moved).max() == 0.0


def test_trunk_self_locks_and_legs_sink_without_torque():
    t = Torso()
    t.set_brakes([False, False])
    run(t, 1.0, [0.0, 0.0])
    l = t.truth()["spindle_lengths"]
    assert l[1] == t.l0[1]                          # trunk gravity < its static friction
    assert l[0] == pytest.approx(0.251, abs=1e-4)   # legs sink onto the lower end stop


# ------------------------------------------------------------------ brakes and end stops
def test_brakes_hold_and_release():
    t = Torso()                                     # brakes engaged at power-up
    assert t.truth()["brakes_holding"].all()
    run(t, 0.5, [0.0, 0.0])
    assert t.truth()["spindle_lengths"].tolist() == t.l0.tolist()
    run(t, 0.5, [0.3, -0.3])                        # below the holding torque
    assert t.truth()["spindle_lengths"].tolist() == t.l0.tolist()
    t.set_brakes([False, True])
    run(t, 0.3, [0.0, 0.0])
    l = t.truth()["spindle_lengths"]
    assert l[0] < t.l0[0] - 1e-3 and l[1] == t.l0[1]
    with pytest.raises(ValueError, match="2 values"):
        t.set_brakes([True])


def test_brake_slips_beyond_its_holding_torque():
    t = Torso()
    run(t, 0.3, [1.2, 0.0])                         # 1.2 Nm > 0.5 Nm brake + friction + load
    assert t.truth()["spindle_lengths"][0] > t.l0[0] + 1e-3


def test_brake_released_fault_lets_the_legs_sink():
    t = Torso()
    assert t.inject("brake_released", "legs", True)
    run(t, 0.3, [0.0, 0.0])
    assert t.truth()["spindle_lengths"][0] < t.l0[0] - 1e-3
    assert not t.truth()["brakes_holding"][0]
    assert t.inject("brake_released", "legs", False)
    l = t.truth()["spindle_lengths"].copy()
    run(t, 0.3)
    assert t.truth()["spindle_lengths"][0] == pytest.approx(l[0], abs=2e-4)   # caught again


def test_end_stops_stop():
    t = Torso()
    t.set_brakes([False, False])
    run(t, 1.5, [0.3, -0.3])
    tr = t.truth()
    assert tr["spindle_lengths"][0] == pytest.approx(0.397, abs=1e-4)
    assert tr["spindle_lengths"][1] == pytest.approx(0.357, abs=1e-4)
    assert np.abs(tr["spindle_velocities"]).max() < 1e-6
    run(t, 0.5, [-0.3, 0.3])                        # and leave the stops again
    assert 0.252 < t.truth()["spindle_lengths"][0] < 0.39
    assert 0.36 < t.truth()["spindle_lengths"][1] < 0.458


# ------------------------------------------------------------------ sensors and interface
@pytest.mark.parametrize("l1,l2", POSES)
def test_callipers_let_the_real_init_component_recover_the_pose(l1, l2):
    t = Torso(overrides={"initial.spindle_lengths": [l1, l2]})
    reading = t.sensors()["calipers"]               # [leg, trunk], before the bus wraps them
    # offset_caliphers (-0.22986, -0.22312) are in the board's channel order [trunk, leg]
    # (the callipers are wired swapped), so the leg's offset is -0.22312
    x_leg, x_trunk = reading + np.array([-0.22312, -0.22986])
    q0 = math.acos((x_leg**2 - 0.157277) / -0.102398) - 0.756629
    q2 = math.acos((x_trunk**2 - 0.154980) / -0.060929) + 0.220697
    q0_true, q2_true = t.joint_angles()
    assert (q0, q2) == pytest.approx((q0_true, q2_true), abs=1e-9)
    assert np.all(reading > 0.5)                    # these callipers read beyond 0.5 m


def test_gas_springs_and_arm_mass_change_the_load():
    ref = Torso().load_torques(np.array([0.30, 0.40]))
    springs = Torso(overrides={"gas_springs.count": [2.0, 2.0]}).load_torques(np.array([0.30, 0.40]))
    assert np.all(springs < ref)                    # they push the torso up
    arms = Torso(overrides={"arms.mass": 20.0})
    q0, q1, q2 = angles_by_hand(0.30, 0.40)
    extra = G * 20.0 * 0.47 * math.cos(q2 - q1 + q0) / (GAIN[1] * geo.trunk_lever(q2))
    assert arms.load_torques(np.array([0.30, 0.40]))[1] - ref[1] == pytest.approx(extra, rel=1e-6)


def test_interface_faults_and_determinism():
    t = Torso(None, np.random.default_rng(2))
    assert t.n_motors == 2 and t.motor_angles().tolist() == [0.0, 0.0]
    assert set(t.truth()) >= {"q0", "q1", "q2", "spindle_lengths"}
    t.set_motor_torques([5.0, np.inf])
    assert t.tau.tolist() == [1.2, 0.0]
    with pytest.raises(ValueError, match="2 torques"):
        t.set_motor_torques([0.0, 0.0, 0.0])
    assert not t.inject("wheel_lifted", "legs", True)
    assert not t.inject("motor_disconnected", "wheel1", True)
    assert t.inject("motor_disconnected", "legs", True)
    t.set_brakes([False, False])
    run(t, 0.3, [0.3, 0.1])
    l = t.truth()["spindle_lengths"]
    assert l[0] < t.l0[0] and l[1] > t.l0[1]        # legs unpowered sink, trunk driven up
    runs = []
    for _ in range(2):
        u = Torso(None, np.random.default_rng(9))
        u.set_brakes([False, False])
        for k in range(300):
            u.set_motor_torques([0.1 * math.sin(k / 30), 0.05 * math.cos(k / 20)])
            u.step(1e-3)
        runs.append(u.motor_angles().tolist())
    assert runs[0] == runs[1]


def _braked_run(compiled: bool, overrides: dict) -> np.ndarray:
    """Lengths, velocities and loads after every step of a run through brakes, a
    released brake, a disconnected motor, both end stops and a changing cycle time."""
    rng = np.random.default_rng(5)
    plant = Torso(overrides=overrides)
    plant.compiled = compiled
    plant.prepare(1e-3)
    rows = []
    for k in range(3000):
        if k == 100:
            plant.set_brakes([False, False])
        if k == 1000:
            plant.inject("brake_released", "legs", True)
            plant.set_brakes([True, True])
        if k == 1300:
            plant.inject("motor_disconnected", "trunk", True)
        if k == 1600:
            plant.inject("motor_disconnected", "trunk", False)
            plant.set_brakes([False, False])
        push = 40.0 * np.sign(np.sin(0.003 * k + np.arange(2))) if k > 2000 else 0.0
        plant.set_motor_torques(0.8 * np.sin(0.004 * k + np.arange(2)) + push
                                + 0.05 * rng.standard_normal(2) + plant.load_torques(plant.l))
        plant.step(1e-3 if k % 5 else 2e-3)
        rows.append(np.concatenate([plant.l, plant.v, plant.load_torques(plant.l)]))
    return np.array(rows)


@pytest.mark.parametrize("overrides", [{}, {"model": "design"}, {"gas_springs.count": [2, 2]}])
def test_the_compiled_step_and_the_python_one_agree(overrides):
    """The per-cycle maths (torso_step.substeps) compiled by numba and run as Python."""
    pytest.importorskip("numba")
    compiled, python = _braked_run(True, overrides), _braked_run(False, overrides)
    np.testing.assert_allclose(compiled, python, rtol=1e-12, atol=1e-15)
    plant = Torso(overrides=overrides)
    assert (compiled[:, :2] <= plant.l_min).any() and (compiled[:, :2] >= plant.l_max).any()
    assert (compiled[:, 2:4] == 0.0).any()          # held: static friction or a brake
