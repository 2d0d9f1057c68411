"""MecanumBase: kinematics, the thesis's identified numbers, drive-train dynamics, friction, faults."""
import numpy as np
import pytest
import scipy.signal
from hypothesis import given, settings
from hypothesis import strategies as st
from budget import examples

from sergio.models.base import WHEELS, MecanumBase, kinematic_matrix, torque_matrix

R_W = 0.075 * 1.0147
L = 0.540
N = 169.0 / 9.0
T = kinematic_matrix(R_W, L)
T_TAU = torque_matrix(R_W, L)
FRICTIONLESS = {"drive.motor_coulomb": 0.0, "floor.rolling_coulomb": 0.0, "floor.roller_coulomb": 0.0}


def run(plant: MecanumBase, seconds: float, wheel_torques=None, dt: float = 1e-3) -> None:
    """Hold wheel torques (motor torque = wheel torque / gear ratio) for ``seconds``."""
    if wheel_torques is not None:
        plant.set_motor_torques(np.asarray(wheel_torques) / N)
    for _ in range(int(round(seconds / dt))):
        plant.step(dt)


def frf(a, b, c, i, freqs):
    """Collocated transfer motor torque i -> motor angle i of a state-space model."""
    eye = np.eye(a.shape[0])
    return np.array([(c @ np.linalg.solve(2j * np.pi * f * eye - a, b[:, i]))[i] for f in freqs])


# ------------------------------------------------------------------ kinematics
def test_kinematic_matrix_is_thesis_eq_2_2_and_the_clue_holds():
    assert T[0].tolist() == pytest.approx([-1 / R_W, 1 / R_W, L / R_W])
    assert T[2].tolist() == pytest.approx([1 / R_W, -1 / R_W, L / R_W])
    # thesis 2.3.3: a base rotation of 0.14 rad/s turns the wheels at about 1.0 rad/s
    assert L / R_W == pytest.approx(7.1, abs=0.01)
    assert np.abs(T @ [0.0, 0.0, 0.14]) == pytest.approx(np.full(4, 1.0), abs=0.01)
    # eq. 2.5 is the minimum-norm inverse of the power balance F = T^T tau
    assert T_TAU == pytest.approx(np.linalg.pinv(T.T))


@settings(max_examples=examples(30), deadline=None)
@given(st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3))
def test_pseudo_inverse_round_trip(v):
    v = np.array(v)
    w = T @ v
    assert np.linalg.pinv(T) @ w == pytest.approx(v, abs=1e-9)
    assert w[0] - w[1] + w[2] - w[3] == pytest.approx(0.0, abs=1e-9)   # eq. 2.8: no slip


def test_plant_uses_the_same_kinematics_as_the_thesis():
    p = MecanumBase()
    assert p.T == pytest.approx(T)
    p.set_velocity([0.3, -0.2, 0.5])
    assert p.truth()["wheel_speeds"] == pytest.approx(T @ [0.3, -0.2, 0.5])
    assert p.truth()["motor_speeds"] == pytest.approx(N * T @ [0.3, -0.2, 0.5])


# ------------------------------------------------------------------ thesis feedforward
def test_parameters_reproduce_the_feedforward_mass_equivalents():
    p = MecanumBase()
    drive = 4 * (p.J_w + N**2 * p.J_m) / R_W**2
    assert p.mass + drive == pytest.approx(70.0, rel=0.01)               # K_a,x = K_a,y
    assert p.inertia + drive * L**2 == pytest.approx(7.0, rel=0.01)      # K_a,phi
    wheel_coulomb = N * p.fc_m + p.fc_roll
    assert 4 * wheel_coulomb / R_W == pytest.approx(20.0, rel=0.01)      # K_c,x


@pytest.mark.parametrize("axis,force,k_a,k_c", [(0, 60.0, 70.0, 20.0), (1, 160.0, 70.0, 80.0),
                                                 (2, 60.0, 7.0, 28.0)])
def test_constant_robot_force_accelerates_as_K_a_r_dd_plus_K_c(axis, force, k_a, k_c):
    """Thesis 2.5: u_R = K_a r'' + K_c sign(r'); the plant reproduces both per direction
    (plus the small viscous part the model adds, which the thesis left out: K_v = 0)."""
    p = MecanumBase()
    f = np.zeros(3)
    f[axis] = force
    run(p, 0.4, T_TAU @ f)
    v0 = p.truth()["velocity"][axis]
    run(p, 0.4)
    v1 = p.truth()["velocity"][axis]
    b_motor = 4 * N**2 * p.b_m / R_W**2
    lx = p.wheel_xy[0, 0]
    viscous = [b_motor, b_motor + 4 * p.b_roller, b_motor * L**2 + 4 * p.b_roller * lx**2][axis]
    assert viscous * 0.5 * (v0 + v1) < 0.1 * force          # a small correction
    assert (v1 - v0) / 0.4 == pytest.approx((force - k_c - viscous * 0.5 * (v0 + v1)) / k_a, rel=0.02)


@pytest.mark.parametrize("force,direction", [
    ([60.0, 0.0, 0.0], [1, 0, 0]), ([-60.0, 0.0, 0.0], [-1, 0, 0]),
    ([0.0, 150.0, 0.0], [0, 1, 0]), ([0.0, 0.0, 50.0], [0, 0, 1]),
    ([100.0, 150.0, 0.0], [1, 1, 0]),
])
def test_torque_pattern_drives_the_base_in_the_expected_direction(force, direction):
    p = MecanumBase()
    run(p, 0.5, T_TAU @ np.array(force))
    v = p.truth()["velocity"]
    for vi, d in zip(v, direction):
        if d == 0:
            assert abs(vi) < 1e-6
        else:
            assert np.sign(vi) == d and abs(vi) > 0.05
    pose = p.truth()["pose"]
    assert np.sign(pose[np.nonzero(direction)[0][0]]) == direction[np.nonzero(direction)[0][0]]


def test_below_the_friction_level_the_base_does_not_move():
    p = MecanumBase()
    run(p, 1.5, T_TAU @ [15.0, 0.0, 0.0])       # K_c,x = 20 N
    assert np.abs(p.truth()["velocity"]).max() < 1e-4   # the springs' transient has settled
    assert np.abs(p.truth()["wheel_speeds"]).max() == 0.0
    assert abs(p.truth()["pose"][0]) < 2e-3      # only the springs' deflection


def test_sideways_friction_is_larger_than_forward():
    fwd, side = MecanumBase(), MecanumBase()
    run(fwd, 0.5, T_TAU @ [60.0, 0.0, 0.0])
    run(side, 0.5, T_TAU @ [0.0, 60.0, 0.0])
    assert fwd.truth()["velocity"][0] > 0.2
    assert abs(side.truth()["velocity"][1]) < 1e-3   # 60 N is below K_c,y = 80 N


# ------------------------------------------------------------------ drive-train dynamics
def test_air_drive_train_compliance_linearised():
    """Wheels in the air: the collocated FRF has its anti-resonance (the compliance the
    thesis reports at 8 Hz) and its resonance at sqrt(k (1/J_w + 1/(n^2 J_m)))."""
    p = MecanumBase(overrides={"config": "air", "drive.damping": 0.0, "drive.motor_viscous": 0.0})
    a, b, c = p.linear_model()
    freqs = np.linspace(2.0, 30.0, 2801)
    mag = np.abs(frf(a, b, c, 0, freqs)) * (2 * np.pi * freqs) ** 2
    assert freqs[np.argmin(mag)] == pytest.approx(8.0, abs=0.02)
    assert freqs[np.argmax(mag)] == pytest.approx(13.6, abs=0.05)
    jm = N**2 * p.J_m
    assert np.sqrt(p.k_d / p.J_w) / (2 * np.pi) == pytest.approx(8.0, rel=1e-3)
    assert np.sqrt(p.k_d * (1 / p.J_w + 1 / jm)) / (2 * np.pi) == pytest.approx(13.6, rel=2e-3)
    # ... and the four wheels are four identical, decoupled SISO systems (thesis 2.3.2)
    assert np.abs(frf(a, b, c, 1, [10.0])) == pytest.approx(np.abs(frf(a, b, c, 0, [10.0])))


def test_air_frf_estimated_from_a_noise_experiment_shows_the_compliance():
    """Simulated plant, as thesis 2.3.1 measures it: white-noise torque on motor 1, FRF
    from cross and auto spectra (tfestimate), here in open loop on lightly damped gears."""
    p = MecanumBase(overrides={"config": "air", "drive.damping": 0.03, "drive.motor_coulomb": 0.0})
    dt, n = 1e-3, 8192
    u = 0.05 * np.random.default_rng(5).standard_normal(n)
    y = np.zeros(n)
    for k in range(n):
        p.set_motor_torques([u[k], 0.0, 0.0, 0.0])
        p.step(dt)
        y[k] = p.motor_angles()[0]
    assert p.truth()["pose"] == pytest.approx(np.zeros(3))        # on blocks
    assert np.abs(p.motor_angles()[1:]).max() == 0.0              # wheels are decoupled
    f, p_uy = scipy.signal.csd(u, y, fs=1 / dt, nperseg=2048, detrend="linear")
    _, p_uu = scipy.signal.welch(u, fs=1 / dt, nperseg=2048, detrend="linear")
    band = (f > 4.0) & (f < 25.0)
    resp = np.abs(p_uy / p_uu)[band] * (2 * np.pi * f[band]) ** 2
    assert f[band][np.argmax(resp)] == pytest.approx(13.6, abs=0.6)
    assert f[band][np.argmin(resp)] == pytest.approx(8.0, abs=0.6)


def test_floor_mass_line_changes_near_11_hz():
    """Thesis 2.3.3: on the floor the change of mass line is near 11 Hz, with a larger
    step (the platform's mass), and the wheel on its contact resonates near 35 Hz."""
    p = MecanumBase()
    a, _, _ = p.linear_model()
    modes = np.abs(np.linalg.eigvals(a)) / (2 * np.pi)
    assert np.any((modes > 10.0) & (modes < 12.0))
    assert np.any((modes > 30.0) & (modes < 40.0))
    a0, b0, c0 = MecanumBase(overrides={"drive.damping": 0.0, "floor.contact_damping": 0.0,
                                        "floor.roller_viscous": 0.0}).linear_model()
    freqs = np.linspace(5.0, 20.0, 1501)
    mag = np.abs(frf(a0, b0, c0, 0, freqs)) * (2 * np.pi * freqs) ** 2
    assert freqs[np.argmax(mag)] == pytest.approx(11.0, abs=0.5)
    low_air = 1 / (N**2 * p.J_m + p.J_w)
    low_floor = (np.abs(frf(a0, b0, c0, 0, [0.3])) * (2 * np.pi * 0.3) ** 2)[0] / N**2
    assert low_floor < low_air / 10        # the mass line before the change is much heavier


def test_thesis_table_2_1_controller_is_robust_on_the_plant():
    """Decoupled velocity control of thesis table 2.1 (gain, weak integrator, 200 Hz
    low-pass, 2 ms delay) on the linearised floor plant in robot space: modulus margins
    of a few dB, as the thesis reports (4.8 / 5.2 / 4.8)."""
    p = MecanumBase()
    a, b, c = p.linear_model()
    pinv = np.linalg.pinv(T)
    freqs = np.logspace(-0.3, 2.5, 300)
    gains, zeros = [180.0, 180.0, 80.0], [30.0, 30.0, 7.0]
    wp = 2 * np.pi * 200.0
    worst = []
    eye = np.eye(a.shape[0])
    for d in range(3):
        s_max = 0.0
        for f in freqs:
            s = 2j * np.pi * f
            plant_r = pinv @ (c @ np.linalg.solve(s * eye - a, b)) @ T_TAU * s / N**2
            ctrl = gains[d] * (s + 2 * np.pi * zeros[d]) / s / ((s / wp) ** 2 + 1.4 * s / wp + 1)
            s_max = max(s_max, abs(1.0 / (1.0 + plant_r[d, d] * ctrl * np.exp(-2e-3 * s))))
        worst.append(20 * np.log10(s_max))
    assert max(worst) < 6.0, worst


def test_closed_loop_velocity_control_tracks_a_reference():
    """The table 2.1 x controller (Tustin at 1 kHz, one sample delay) on the nonlinear plant."""
    p = MecanumBase()
    dt = 1e-3
    wz, wp = 2 * np.pi * 30.0, 2 * np.pi * 200.0
    bz, az = scipy.signal.bilinear(np.polymul([180.0], [1, wz]),
                                   np.polymul([1, 0], [1 / wp**2, 1.4 / wp, 1]), fs=1 / dt)
    zi = np.zeros(3)
    pinv = np.linalg.pinv(T)
    prev, held, errs = np.zeros(4), np.zeros(4), []
    for k in range(2500):
        ang = p.motor_angles() / N
        vx = (pinv @ ((ang - prev) / dt))[0]
        prev = ang
        ref = 0.5 * min(k * dt, 1.0)
        u, zi = scipy.signal.lfilter(bz, az, [ref - vx], zi=zi)
        p.set_motor_torques(held)
        held = T_TAU @ [u[0], 0.0, 0.0] / N
        p.step(dt)
        errs.append(ref - vx)
    assert abs(np.mean(errs[-500:])) < 0.005          # integral action: no static error
    assert np.abs(errs).max() < 0.05
    assert p.truth()["velocity"][0] == pytest.approx(0.5, abs=0.06)
    assert abs(p.truth()["velocity"][1]) < 1e-6 and abs(p.truth()["velocity"][2]) < 1e-6


# ------------------------------------------------------------------ energy and passivity
@pytest.mark.parametrize("overrides", [{}, FRICTIONLESS])
def test_with_zero_torque_the_base_decelerates_and_energy_never_grows(overrides):
    p = MecanumBase(overrides=overrides)
    p.set_velocity([0.3, 0.3, 0.4])
    energies = [p.energy()]
    for _ in range(1500):
        p.step(1e-3)
        energies.append(p.energy())
    e = np.array(energies)
    assert np.all(np.diff(e) <= 1e-9 * e[0])
    assert e[-1] < e[0]
    v = p.truth()["velocity"]
    if overrides:    # viscous losses only: slower, but slowing (the frame turns: compare norms)
        assert np.hypot(v[0], v[1]) < np.hypot(0.3, 0.3) and abs(v[2]) < 0.4
    else:
        assert np.abs(v).max() < 1e-4 and np.abs(p.truth()["wheel_speeds"]).max() < 1e-6


def test_substep_size_hardly_matters():
    coarse = MecanumBase()
    fine = MecanumBase(overrides={"integration.max_substep": 1e-4})
    for p in (coarse, fine):
        run(p, 0.5, T_TAU @ [80.0, 100.0, 20.0])
    # first order in the friction impulses: ~1 % at the default 1 ms
    assert coarse.truth()["velocity"] == pytest.approx(fine.truth()["velocity"], rel=5e-3, abs=1e-5)
    assert coarse.motor_angles() == pytest.approx(fine.motor_angles(), rel=1.5e-2)


def test_traction_limit_lets_the_wheels_spin():
    p = MecanumBase()
    p.set_motor_torques(np.sign(T_TAU @ [1.0, 0.0, 0.0]) * 1.2)   # far above mu M g
    for _ in range(500):
        p.step(1e-3)
    tr = p.truth()
    rolling = (T @ tr["velocity"])
    assert p.slipping.all()
    assert np.all(np.abs(tr["wheel_speeds"]) > 1.5 * np.abs(rolling))
    # what the floor passes on is bounded by the traction: a <= mu g
    assert 0.5 * 9.81 < tr["velocity"][0] / 0.5 < 0.6 * 9.81
    p.set_motor_torques(np.zeros(4))
    for _ in range(1500):
        p.step(1e-3)
    assert not p.slipping.any()                 # the wheels grip again and the base rolls


# ------------------------------------------------------------------ interface and faults
def test_interface_shapes_and_limits():
    p = MecanumBase(None, np.random.default_rng(3))
    assert p.n_motors == 4 and p.motor_angles().shape == (4,)
    assert p.sensors() == {}
    p.set_brakes(np.array([True]))        # no brakes: ignored
    p.set_motor_torques([5.0, -5.0, np.nan, 0.1])
    assert p.tau.tolist() == [1.2, -1.2, 0.0, 0.1]
    with pytest.raises(ValueError, match="4 torques"):
        p.set_motor_torques([0.0, 0.0])
    with pytest.raises(ValueError, match="dt"):
        p.step(0.0)
    assert set(p.truth()) >= {"pose", "velocity", "wheel_speeds"}
    # no contact spring: the wheels could not hold the platform (the traction limit
    # divides by it); on blocks, config air says so instead
    with pytest.raises(ValueError, match="floor.contact_stiffness must be positive"):
        MecanumBase(overrides={"floor.contact_stiffness": 0.0})


def test_faults_wheel_lifted_blocked_and_motor_disconnected():
    torques = T_TAU @ [60.0, 0.0, 0.0]
    ref = MecanumBase()
    run(ref, 0.3, torques)

    lifted = MecanumBase()
    assert lifted.inject("wheel_lifted", "wheel1", True)
    run(lifted, 0.3, torques)
    w = lifted.truth()["wheel_speeds"]
    assert abs(w[0]) > 5 * abs(ref.truth()["wheel_speeds"][0])   # spins freely in the air
    assert abs(lifted.truth()["slip_indicator"][0]) > 1.0

    blocked = MecanumBase()
    assert blocked.inject("wheel_blocked", "wheel2", True)
    run(blocked, 0.3, torques)
    assert blocked.truth()["wheel_speeds"][1] == 0.0
    assert blocked.truth()["velocity"][0] < ref.truth()["velocity"][0]

    cut = MecanumBase()
    for wheel in WHEELS:
        assert cut.inject("motor_disconnected", wheel, True)
    run(cut, 0.3, torques)
    assert np.abs(cut.motor_angles()).max() == 0.0
    for wheel in WHEELS:
        cut.inject("motor_disconnected", wheel, False)
    run(cut, 0.3, torques)
    assert cut.truth()["velocity"][0] > 0.05


def test_unknown_faults_are_refused():
    p = MecanumBase()
    assert not p.inject("wheel_blocked", "wheel5", True)
    assert not p.inject("brake_released", "wheel1", True)
    assert not p.inject("motor_disconnected", "legs", True)


def test_deterministic_with_a_seed_and_seeded_imperfections():
    var = {"variation.wheel_radius_std": 0.005, "variation.misalignment_std": 0.005}
    a = MecanumBase(None, np.random.default_rng(7), var)
    b = MecanumBase(None, np.random.default_rng(7), var)
    c = MecanumBase(None, np.random.default_rng(8), var)
    for p in (a, b, c):
        run(p, 0.5, T_TAU @ [0.0, 120.0, 0.0])
    assert a.motor_angles().tolist() == b.motor_angles().tolist()
    assert a.truth()["pose"].tolist() == b.truth()["pose"].tolist()
    assert a.truth()["pose"].tolist() != c.truth()["pose"].tolist()
    # thesis 2.6.2: misaligned wheels make sideways driving turn a little
    assert 0.0 < abs(a.truth()["pose"][2]) < 0.05
    ideal = MecanumBase(None, np.random.default_rng(7))
    run(ideal, 0.5, T_TAU @ [0.0, 120.0, 0.0])
    assert abs(ideal.truth()["pose"][2]) < 1e-9


def test_prepare_computes_the_first_cycles_discretisation_in_advance():
    # the bus calls prepare(dt) when the master starts: a real-time first cycle has no
    # milliseconds for a matrix exponential
    plant = MecanumBase()
    plant.prepare(0.001)
    assert len(plant._discrete) == 1
    ready = dict(plant._discrete)
    plant.set_motor_torques(np.array([0.1, -0.1, 0.1, -0.1]))
    plant.step(0.001)
    assert plant._discrete.keys() == ready.keys()


def _faulted_run(compiled: bool, overrides: dict, dts: tuple[float, ...]) -> np.ndarray:
    """States, pose and slip flags after every step of a run that lifts, blocks and
    disconnects wheels and drives hard enough to slip."""
    rng = np.random.default_rng(3)
    plant = MecanumBase(overrides=overrides)
    plant.compiled = compiled
    plant.prepare(dts[0])
    events = {300: ("wheel_lifted", "wheel2", True), 500: ("wheel_lifted", "wheel2", False),
              700: ("wheel_blocked", "wheel3", True), 800: ("wheel_blocked", "wheel3", False),
              900: ("motor_disconnected", "wheel1", True), 1000: ("motor_disconnected", "wheel1", False)}
    rows = []
    for k in range(1400):
        if k in events:
            assert plant.inject(*events[k])
        amp = 0.6 if 1100 < k < 1250 else 0.15
        plant.set_motor_torques(amp * np.sin(0.01 * k + np.arange(4)) + 0.02 * rng.standard_normal(4))
        plant.step(dts[k % len(dts)])
        rows.append(np.concatenate([plant.x, plant.pose, plant.slipping]))
    return np.array(rows)


@pytest.mark.parametrize("overrides", [{"floor.traction_coefficient": 0.05}, {},
                                       {"config": "air"}, {"integration.max_substep": 4e-4}])
def test_the_compiled_step_and_the_python_one_agree(overrides):
    """The per-cycle maths (base_step.substeps) compiled by numba and run as Python, one
    substep a cycle and several, through slip, faults and a changing cycle time."""
    pytest.importorskip("numba")
    dts = (1e-3, 1e-3, 2.5e-3)
    compiled = _faulted_run(True, overrides, dts)
    python = _faulted_run(False, overrides, dts)
    np.testing.assert_array_equal(compiled[:, -4:], python[:, -4:])    # slip: discrete events
    np.testing.assert_allclose(compiled[:, :-4], python[:, :-4], rtol=1e-12, atol=1e-15)
    if overrides.get("floor.traction_coefficient"):
        assert compiled[:, -4:].any()      # the run does slip


@pytest.mark.parametrize("jit", [True, False])
def test_the_bus_runs_the_plants_step_in_the_engines_mode(jit):
    """--no-jit reaches the plants: the master's engine says how their steps run."""
    from blocks.soem_master.soem_master_component import SoemMasterComponent
    from deployer.core import Activity, Engine

    engine = Engine(jit=jit)
    soem = engine.add(SoemMasterComponent("Soem"))
    engine.set_activity(soem, Activity(0.001))
    assert soem.configure(), soem.last_error
    assert soem.start(), soem.last_error
    assert soem.sim.plants["base"].compiled is jit and soem.sim.plants["torso"].compiled is jit


def test_a_state_put_in_from_outside_is_taken_as_floats():
    # the step updates x and pose in place: an int array put in by a caller must not
    # truncate the motion, nor a read-only one fail
    plant = MecanumBase()
    plant.pose = np.array([1, 2, 0])
    x = np.zeros(23)
    x.flags.writeable = False
    plant.x = x
    plant.set_motor_torques(np.array([-0.1, 0.1, 0.1, -0.1]))
    run(plant, 0.2)
    assert plant.pose.dtype == np.float64 and 0.001 < np.hypot(*(plant.pose[:2] - [1, 2])) < 0.1
    assert np.abs(plant.x).max() > 0.0
