"""SOURCES::ReferenceGenerator: trapezoidal profiles within limits, reaching clamped goals."""
import logging
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from budget import examples

from deployer.testing import Harness

from blocks.sources.reference_generator import ReferenceGenerator, clamp_goals, profile_step
from deployer.core import Activity, ConnPolicy, Engine, State, TaskContext, connect
from deployer.core.errors import PropertyTypeError

TOL = 1e-9


def trapezoid_time(d, vmax, amax):
    """Duration of the continuous-time rest-to-rest trapezoid (or triangle)."""
    return d / vmax + vmax / amax if d >= vmax ** 2 / amax else 2 * math.sqrt(d / amax)


# ---------------------------------------------------------------- the profile itself

joint = st.tuples(
    st.floats(0.01, 100.0),       # amax
    st.floats(0.5, 60.0),         # steps from rest to vmax: vmax = m * amax * dt
    st.booleans(),                # bounded?
    st.floats(-3.0, 0.0), st.floats(0.0, 3.0),   # bounds, in units of vmax^2/amax
)


@settings(max_examples=examples(25), deadline=None)
@given(dt=st.sampled_from([0.001, 0.0005, 0.01]),
       joints=st.lists(joint, min_size=1, max_size=3),
       moves=st.lists(st.tuples(st.lists(st.floats(-5.0, 5.0), min_size=3, max_size=3), st.booleans()),
                      min_size=1, max_size=5))
def test_profile_never_exceeds_limits_and_reaches_every_clamped_goal(dt, joints, moves):
    n = len(joints)
    amax = np.array([j[0] for j in joints])
    m = np.array([j[1] for j in joints])
    vmax = m * amax * dt
    scale = vmax ** 2 / amax
    bounded = np.array([j[2] for j in joints])
    lo = np.where(bounded, np.array([j[3] for j in joints]) * scale, 0.0)
    hi = np.where(bounded, np.array([j[4] for j in joints]) * scale, 0.0)
    # a bounded joint with both bounds 0 would be unbounded: nudge it
    hi = np.where(bounded & (lo == 0) & (hi == 0), scale, hi)
    long_hold = int(14 * m.max()) + 20
    x, v = np.zeros(n), np.zeros(n)
    for k, (raw, is_long) in enumerate(moves):
        raw = np.array(raw[:n]) * scale
        goal = clamp_goals(raw, lo, hi)
        inside = np.where(bounded, (goal >= lo) & (goal <= hi), True)
        assert inside.all()
        np.testing.assert_array_equal(goal[~bounded], raw[~bounded])  # 0/0: unbounded
        steps = long_hold if (is_long or k == len(moves) - 1) else 1 + int(m.max()) // 2
        for _ in range(steps):
            x1, v1, a = profile_step(x, v, goal, vmax, amax, dt)
            assert np.all(np.abs(v1) <= vmax * (1 + TOL))
            assert np.all(np.abs(a) <= amax * (1 + TOL))
            assert np.all(np.abs(v1 - v) <= amax * dt * (1 + TOL))
            # positions follow the velocities (a snap moves at most 0.5 amax dt^2)
            assert np.all(np.abs(x1 - x - v1 * dt) <= 0.5 * amax * dt * dt * (1 + TOL) + 1e-12 * scale)
            # starting inside the bounds, the profile never leaves them
            assert np.all(~bounded | ((x1 >= lo - 1e-9 * scale) & (x1 <= hi + 1e-9 * scale)))
            x, v = x1, v1
        if steps == long_hold:
            np.testing.assert_array_equal(x, goal)
            np.testing.assert_array_equal(v, 0.0)


@settings(max_examples=examples(30), deadline=None)
@given(amax=st.floats(0.05, 20.0), m=st.floats(1.0, 80.0), d=st.floats(0.0, 6.0), sign=st.sampled_from([-1, 1]))
def test_a_single_move_is_an_accelerate_coast_decelerate_trapezoid(amax, m, d, sign):
    dt = 0.001
    vmax = m * amax * dt
    d *= vmax ** 2 / amax
    x, v, speeds = np.zeros(1), np.zeros(1), []
    goal = np.array([sign * d])
    for _ in range(int(10 * m) + 20):
        x, v, _a = profile_step(x, v, goal, np.array([vmax]), np.array([amax]), dt)
        speeds.append(sign * v[0])
        if x[0] == goal[0] and v[0] == 0:
            break
    speeds = np.array(speeds)
    assert x[0] == goal[0] and v[0] == 0.0
    assert np.all(speeds >= -1e-12 * vmax)  # never moves away: no overshoot
    peak = int(np.argmax(speeds))
    assert np.all(np.diff(speeds[:peak + 1]) >= -1e-12 * vmax)   # accelerate (and coast)
    assert np.all(np.diff(speeds[peak:]) <= 1e-12 * vmax)        # then only decelerate
    # as fast as the continuous trapezoid, to within a few samples
    t = (len(speeds) - 1) * dt
    assert abs(t - trapezoid_time(d, vmax, amax)) <= 3 * dt


def test_goal_behind_the_motion_makes_it_brake_at_full_deceleration():
    dt, vmax, amax = 0.001, np.array([1.0]), np.array([2.0])
    x, v = np.zeros(1), np.array([1.0])
    x, v, a = profile_step(x, v, np.array([-1.0]), vmax, amax, dt)
    assert a[0] == -2.0 and v[0] == 1.0 - 2.0 * dt


# ---------------------------------------------------------------- the component

TORSO = {"vector_size": 2, "number_of_inports": 2, "inport_sizes": [1, 1], "InterpolatorDt": 0.001,
         "minPosition": [0.259, 0.360], "maxPosition": [0.394, 0.456],
         "maxVelocity": [0.024, 0.024], "maxAcceleration": [0.024, 0.024]}


def test_goal_ports_are_made_at_configure_and_not_duplicated():
    comp = ReferenceGenerator("ref")
    assert "posin1" not in comp.ports
    for k, val in TORSO.items():
        comp.property(k).set(val)
    assert comp.configure()
    assert comp.ports["posin1"].size == 1 and comp.ports["posin2"].size == 1
    assert comp.configure()
    assert sorted(p for p in comp.ports if p.startswith("posin")) == ["posin1", "posin2"]
    assert comp.cleanup()
    comp.number_of_inports, comp.inport_sizes = 1, [2]
    assert comp.configure()
    assert sorted(p for p in comp.ports if p.startswith("posin")) == ["posin1"]
    assert comp.ports["posin1"].size == 2


def test_configure_and_start_refuse_bad_properties():
    h = Harness(ReferenceGenerator, {**TORSO, "inport_sizes": [1, 2]}, period=0.001)
    assert not h.configured
    assert "uut: property inport_sizes sums to 3 ([1, 2]), vector_size is 2" in h.comp.last_error
    h = Harness(ReferenceGenerator, {**TORSO, "inport_sizes": [2]}, period=0.001)
    assert not h.configured and "inport_sizes has 1 entry ([2]), number_of_inports is 2" in h.comp.last_error
    h = Harness(ReferenceGenerator, {**TORSO, "maxVelocity": [0.024]}, period=0.001)
    assert h.configured and not h.started
    assert "maxVelocity has 1 entry ([0.024]), vector_size is 2" in h.comp.last_error
    h = Harness(ReferenceGenerator, {**TORSO, "maxAcceleration": [0.024, 0.0]}, period=0.001)
    assert not h.started and "maxAcceleration[1] = 0 must be positive" in h.comp.last_error
    h = Harness(ReferenceGenerator, {**TORSO, "minPosition": [0.5, 0.36]}, period=0.001)
    assert not h.started and "minPosition exceeds maxPosition at element(s) [0]" in h.comp.last_error
    h = Harness(ReferenceGenerator, {**TORSO, "InterpolatorDt": 0.0}, period=0.001)
    assert not h.started and "InterpolatorDt" in h.comp.last_error and "must be positive" in h.comp.last_error


def test_torso_move_from_initial_pos_to_clamped_goals():
    h = Harness(ReferenceGenerator, TORSO, period=0.001, start=False)
    h.feed("initial_pos", np.array([0.30, 0.40]))
    assert h.comp.start()
    h.feed("posin1", np.array([0.50]))   # above maxPosition 0.394
    h.feed("posin2", np.array([0.10]))   # below minPosition 0.360
    n = int(trapezoid_time(0.094, 0.024, 0.024) / 0.001) + 50
    h.step(n)
    pos, vel, acc = (np.array(h.outputs(p)) for p in ("posout", "velout", "accout"))
    np.testing.assert_allclose(pos[0], [0.30, 0.40], atol=1e-7)  # starts at rest on initial_pos
    np.testing.assert_array_equal(pos[-1], [0.394, 0.360])
    np.testing.assert_array_equal(vel[-1], [0.0, 0.0])
    assert np.all(np.abs(vel) <= 0.024 * (1 + TOL)) and np.all(np.abs(acc) <= 0.024 * (1 + TOL))
    assert np.abs(vel).max() == 0.024  # the long leg coasts at maxVelocity
    assert np.all(pos <= [0.394 + 1e-12, 0.456]) and np.all(pos >= [0.259, 0.360 - 1e-12])


def test_unbounded_when_both_bounds_are_zero():
    props = {**TORSO, "minPosition": [0.0, 0.0], "maxPosition": [0.0, 0.0],
             "maxVelocity": [10.0, 10.0], "maxAcceleration": [10.0, 10.0]}
    h = Harness(ReferenceGenerator, props, period=0.001)
    h.run({"initial_pos": np.zeros(2), "posin1": np.array([-5.0]), "posin2": np.array([7.0])})
    h.step(2000)
    np.testing.assert_array_equal(h.output("posout"), [-5.0, 7.0])


def test_waits_for_initial_pos_and_reset_reference_returns_to_it(caplog):
    h = Harness(ReferenceGenerator, TORSO, period=0.001)
    with caplog.at_level(logging.ERROR, logger="deployer"):
        h.step(5)
    assert h.output("posout") is None  # never drives towards zero
    assert sum("initial_pos" in r.getMessage() for r in caplog.records) == 1
    h.feed("initial_pos", np.array([0.35, 0.45]))
    h.feed("posin1", np.array([0.30]))
    h.step(500)
    pos = h.output("posout")
    assert pos[0] < 0.35 and pos[1] == 0.45
    h.feed("initial_pos", np.array([0.33, 0.44]))
    h.comp.operation("resetReference")()
    h.step(3)
    np.testing.assert_array_equal(h.output("posout"), [0.33, 0.44])
    np.testing.assert_array_equal(h.output("velout"), [0.0, 0.0])  # at rest, holding there


def test_a_nan_goal_is_ignored_and_the_joint_keeps_its_last_valid_goal(caplog):
    """A goal is a command: a NaN one is dropped (reported once) and the reference goes on
    being written every period, towards the last valid goal."""
    h = Harness(ReferenceGenerator, TORSO, period=0.001, start=False)
    h.feed("initial_pos", np.array([0.30, 0.40]))
    assert h.comp.start()
    h.run({"posin1": np.array([0.31])})
    with caplog.at_level(logging.ERROR, logger="deployer"):
        h.run({"posin1": np.array([np.nan])}, n=3)
        h.run({"posin2": np.array([np.inf])})
    assert h.comp.state == State.Running
    assert len(h.outputs("posout")) == 5
    np.testing.assert_array_equal(h.comp.goal, [0.31, 0.40])
    h.step(3000)
    np.testing.assert_array_equal(h.output("posout"), [0.31, 0.40])
    messages = [r.getMessage() for r in caplog.records]
    assert sum("input posin1 received the goal [nan]" in m for m in messages) == 1
    assert sum("input posin2 received the goal [inf]" in m for m in messages) == 1


def test_goal_sizes_follow_the_library_rule(caplog):
    h = Harness(ReferenceGenerator, {**TORSO, "number_of_inports": 1, "inport_sizes": [2]},
                period=0.001, start=False)
    h.feed("initial_pos", np.array([0.30, 0.40]))
    assert h.comp.start()
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.run({"posin1": np.array([0.35, 0.45, 9.0])})    # the extra element is ignored
        np.testing.assert_array_equal(h.comp.goal, [0.35, 0.45])
        h.run({"posin1": np.array([0.30])})               # the missing one reads 0: clamped
    np.testing.assert_array_equal(h.comp.goal, [0.30, 0.360])
    messages = [r.getMessage() for r in caplog.records]
    assert sum("input posin1 received 3 values where 2 are expected" in m for m in messages) == 1


def test_an_invalid_initial_pos_makes_the_outputs_nan_until_a_valid_one_arrives(caplog):
    h = Harness(ReferenceGenerator, TORSO, period=0.001, start=False)
    h.feed("initial_pos", np.array([0.30, np.nan]))
    with caplog.at_level(logging.ERROR, logger="deployer"):
        assert h.comp.start()
        h.step(3)
    for port in ("posout", "velout", "accout"):
        assert len(h.outputs(port)) == 3 and np.isnan(np.array(h.outputs(port))).all()
    assert sum("input initial_pos received [0.3, nan]" in r.getMessage() for r in caplog.records) == 1
    h.feed("initial_pos", np.array([0.30, 0.40]))
    h.step()
    np.testing.assert_array_equal(h.output("posout"), [0.30, 0.40])
    h.feed("initial_pos", np.array([np.inf, 0.40]))
    h.comp.operation("resetReference")()                  # a reset onto a bad seed: NaN again
    h.step()
    assert np.isnan(h.output("posout")).all()


def test_without_initial_pos_connection_it_starts_at_zero(caplog):
    eng = Engine()
    ref = eng.add(ReferenceGenerator("ref"))
    eng.set_activity(ref, Activity(0.002))
    props = {**TORSO, "InterpolatorDt": 0.001, "minPosition": [0.0, 0.0], "maxPosition": [0.0, 0.0]}
    for k, val in props.items():
        ref.property(k).set(val)
    assert ref.configure()
    with caplog.at_level(logging.WARNING, logger="deployer"):
        assert ref.start()
    assert any("InterpolatorDt" in r.getMessage() and "activity period" in r.getMessage() for r in caplog.records)
    src = eng.add(TaskContext("src"))
    goal = src.add_output("g", "doubles", size=1)
    connect(goal, ref.ports["posin1"], ConnPolicy())
    goal.write(np.array([0.001]))
    eng.step()
    assert ref.posout.last is not None and ref.posout.last[1] == 0.0


def test_a_goal_clamps_only_its_own_joints():
    h = Harness(ReferenceGenerator, TORSO, period=0.001, start=False)
    h.feed("initial_pos", np.array([0.30, 0.30]))  # joint 2 sits below its minPosition 0.360
    assert h.comp.start()
    h.run({"posin1": np.array([0.31])})
    h.step(3000)
    np.testing.assert_array_equal(h.output("posout"), [0.31, 0.30])


def test_a_bad_limit_written_while_running_is_refused_and_the_profile_goes_on():
    h = Harness(ReferenceGenerator, TORSO, period=0.001, start=False)
    h.feed("initial_pos", np.array([0.30, 0.40]))
    assert h.comp.start()
    h.run({"posin1": np.array([0.35]), "posin2": np.array([0.44])}, n=20)
    assert h.output("velout")[0] > 0
    for prop, bad, words in (("maxVelocity", [0.024, -1.0], "maxVelocity[1] = -1 must be positive"),
                             ("maxAcceleration", [0.024, np.nan], "maxAcceleration[1] = nan is not a finite"),
                             ("minPosition", [0.5, 0.36], "minPosition exceeds maxPosition"),
                             ("maxPosition", [0.394], "maxPosition has 1 entry ([0.394]), vector_size is 2"),
                             ("InterpolatorDt", 0.0, "= 0 must be positive")):
        with pytest.raises(PropertyTypeError, match="refused while uut runs") as err:
            h.comp.property(prop).set(bad)
        assert words in str(err.value)
    with pytest.raises(PropertyTypeError, match="inport_sizes cannot change while uut runs"):
        h.comp.property("inport_sizes").set([2, 0])
    before = h.output("posout").copy()
    h.step(5)
    assert h.output("posout")[0] > before[0]              # still moving, with the old limits
    assert np.all(np.abs(np.array(h.outputs("velout"))) <= 0.024 * (1 + TOL))
    h.comp.property("maxVelocity").set([0.01, 0.01])      # a good write takes effect
    h.step(2000)
    assert np.abs(np.array(h.outputs("velout")[-1000:])).max() <= 0.01 * (1 + TOL)


def test_clamp_goals_is_numpys_clip_bit_for_bit():
    # exact on any CPU: a clip only compares and selects, it rounds nothing
    special = [0.0, -0.0, 1.0, -1.0, 0.26, 0.39, 5e-324, math.inf, -math.inf, math.nan]
    rng = np.random.default_rng(3)
    for _ in range(3000):
        goal, lower, upper = (np.array(rng.choice(special, 3)) for _ in range(3))
        expected = np.where((lower != 0) | (upper != 0), np.clip(goal, lower, upper), goal)
        got = clamp_goals(goal, lower, upper)
        assert got.dtype == expected.dtype and got.tobytes() == expected.tobytes(), (goal, lower, upper)
