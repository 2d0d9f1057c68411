"""ROS::ReadTwistMsg: bounded, rate-limited, timed-out velocity reference from cmd_vel."""
import itertools
import logging
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from budget import examples

from blocks.ros.read_twist_msg import ReadTwistMsg
from deployer.core import ConnPolicy, State, connect
from deployer.core.errors import PropertyTypeError
from deployer.core.msgs import Twist, Vector3
from deployer.testing import Harness

DT = 0.01
# SERGIO's settings (tue-interfaces.md), with a short timeout to keep the tests quick.
PROPS = {"max_start_vel": 0.7, "max_vel": [1.8, 1.0, 3.0], "max_acc": [0.7, 0.7, 2.0], "max_interval": 0.2}


def twist(vx: float, vy: float = 0.0, wz: float = 0.0) -> Twist:
    return Twist(linear=Vector3(vx, vy, 0.0), angular=Vector3(0.0, 0.0, wz))


def make(props: dict | None = None, tick: float = DT, **kw) -> Harness:
    return Harness(ReadTwistMsg, {**PROPS, **(props or {})}, period=DT, tick=tick, **kw)


def out(h: Harness) -> np.ndarray:
    return np.asarray(h.output("out"))


def test_ramps_at_max_acc_then_holds_the_command():
    h = make()
    assert h.started
    h.feed("cmd_vel", twist(0.5, -0.3, 0.6))
    h.step()
    # first period: one acceleration step per axis
    np.testing.assert_allclose(out(h), [0.7 * DT, -0.7 * DT, 2.0 * DT])
    np.testing.assert_allclose(h.output("out_acc"), [0.7, -0.7, 2.0])
    for _ in range(15):  # keep the stream alive well inside max_interval
        h.feed("cmd_vel", twist(0.5, -0.3, 0.6))
        h.step(5)
    np.testing.assert_array_equal(out(h), [0.5, -0.3, 0.6])
    np.testing.assert_array_equal(h.output("out_acc"), [0.0, 0.0, 0.0])
    # the ramp took ceil(v / (a dt)) periods per axis
    vx = np.array([s[0] for s in h.outputs("out")])
    assert np.argmax(vx >= 0.5) == math.ceil(0.5 / (0.7 * DT)) - 1


def test_clamps_to_max_vel():
    h = make()
    h.feed("cmd_vel", twist(0.1))  # a small first command starts the stream
    h.step()
    for _ in range(60):
        h.feed("cmd_vel", twist(9.0, -9.0, 9.0))
        h.step(5)
    np.testing.assert_array_equal(out(h), [1.8, -1.0, 3.0])


def test_refuses_to_start_above_max_start_vel(caplog):
    h = make()
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for _ in range(10):
            h.feed("cmd_vel", twist(0.0, 0.0, 0.8))  # 0.8 rad/s > 0.7
            h.step()
    np.testing.assert_array_equal(out(h), [0.0, 0.0, 0.0])
    refusals = [r for r in caplog.records if "max_start_vel" in r.getMessage()]
    assert len(refusals) == 1 and "uut" in refusals[0].getMessage()
    h.feed("cmd_vel", twist(0.0, 0.0, 0.7))  # at the limit: accepted
    h.step()
    assert out(h)[2] == pytest.approx(2.0 * DT)
    for _ in range(20):  # once following, larger commands are followed
        h.feed("cmd_vel", twist(1.5, 0.0, 2.5))
        h.step(5)
    assert out(h)[0] > 0.6 and out(h)[2] > 2.0


def test_timeout_on_the_engine_clock_sets_the_target_to_zero_and_rearms_the_start_check():
    h = make()
    h.feed("cmd_vel", twist(0.3))
    h.step(50)  # 0.5 s: no new command, but the timeout is 0.2 s
    samples = np.array(h.outputs("out"))[:, 0]
    t = np.arange(len(samples)) * DT
    peak = np.argmax(samples)
    # the reference climbs for max_interval, then ramps back to exactly zero
    assert t[peak] == pytest.approx(0.2, abs=DT + 1e-9)
    assert samples[-1] == 0.0
    # after the timeout the stream must start small again
    h.feed("cmd_vel", twist(1.0))
    h.step(5)
    assert out(h)[0] == 0.0


def test_commands_within_max_interval_keep_the_target():
    h = make()
    for _ in range(40):
        h.feed("cmd_vel", twist(0.2))
        h.step(19)  # one command every 0.19 s < max_interval
    assert out(h)[0] == 0.2


def test_nan_and_inf_commands_are_ignored_and_logged_once(caplog):
    h = make()
    h.feed("cmd_vel", twist(0.2))
    h.step(10)
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for bad in (math.nan, math.inf, -math.inf, math.nan):
            h.feed("cmd_vel", twist(bad, 0.1))
            h.step()
    v = out(h)
    assert np.all(np.isfinite(v)) and v[1] == 0.0  # the bad commands' vy was not taken either
    assert v[0] == pytest.approx(0.7 * DT * 14)
    assert sum("not finite" in r.getMessage() for r in caplog.records) == 1
    # ignored commands do not keep the stream alive: it times out after the last good one
    h.step(30)
    assert out(h)[0] < 0.2 * 0.99


def test_keeps_limits_with_extra_event_triggered_updates():
    # base tick 1 ms, period 10 ms: a command triggers an update between periods; the
    # ramp uses the engine clock, so the acceleration limit still holds.
    h = make(tick=0.001)
    times, vals = [], []
    for k in range(300):
        if k % 7 == 3:
            h.feed("cmd_vel", twist(0.15, 0.0, -0.5))
        before = len(h.outputs("out"))
        h.step()
        if len(h.outputs("out")) > before:
            times.append(h.engine.now() - 0.001)
            vals.append(h.output("out"))
    times, vals = np.array(times), np.array(vals)
    assert len(times) > 30  # more updates than periods (30): the events ran it too
    dv = np.abs(np.diff(vals, axis=0))
    dt = np.diff(times)[:, None]
    assert np.all(dv <= np.array([0.7, 0.7, 2.0]) * dt * (1 + 1e-9) + 1e-12)
    np.testing.assert_allclose(vals[-1], [0.15, 0.0, -0.5])


def test_a_command_sent_before_start_is_not_followed():
    h = make(start=False)
    h.feed("cmd_vel", twist(0.5))
    assert h.comp.start()
    h.step(5)
    assert out(h)[0] == 0.0


def test_stop_writes_zero():
    h = make()
    h.feed("cmd_vel", twist(0.5))
    h.step(10)
    assert out(h)[0] > 0
    h.comp.stop()
    np.testing.assert_array_equal(out(h), [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(h.output("out_acc"), [0.0, 0.0, 0.0])


@pytest.mark.parametrize("props, text", [
    ({"max_vel": [1.8, 1.0]}, "uut: property max_vel needs 3 entries (vx, vy, wz), got 2: [1.8, 1.0]"),
    ({"max_acc": [0.7, -0.7, 2.0]}, "uut: property max_acc[1] = -0.7 must be positive"),
    ({"max_acc": [0.7, math.inf, 2.0]}, "uut: property max_acc[1] = inf is not a finite number"),
    ({"max_interval": 0.0}, "uut: property max_interval = 0 must be positive"),
    ({"max_start_vel": -1.0}, "uut: property max_start_vel = -1 must be positive"),
    ({"max_start_vel": math.nan}, "uut: property max_start_vel = nan is not a finite number"),
])
def test_bad_properties_refuse_start(props, text):
    h = make(props)
    assert h.configured and not h.started and h.comp.state == State.Stopped
    assert h.comp.last_error == text


def test_start_needs_a_periodic_activity():
    h = Harness(ReadTwistMsg, PROPS)  # event-driven
    assert not h.started
    assert "uut" in h.comp.last_error and "periodic" in h.comp.last_error


def test_start_needs_cmd_vel_connected():
    h = make(start=False)
    h.comp.cmd_vel.disconnect()
    assert not h.comp.start()
    assert "uut" in h.comp.last_error and "cmd_vel" in h.comp.last_error


# -- property test: no input stream makes the output leave the limits ------------------
small = st.floats(-0.7, 0.7)
large = st.floats(-4.0, 4.0)
wild = st.sampled_from([math.nan, math.inf, -math.inf, 1e300, -1e300, 0.0, 0.7, -0.7])
command = st.one_of(st.tuples(small, small, small), st.tuples(large, large, large),
                    st.tuples(st.one_of(large, wild), st.one_of(small, wild), st.one_of(large, wild)))
# (ticks without a message, then a burst of messages delivered in one tick)
event = st.tuples(st.integers(0, 40), st.lists(command, min_size=1, max_size=4))


@given(events=st.lists(event, max_size=25), start_vel=st.sampled_from([0.7, 5.0]),
       acc_scale=st.sampled_from([1.0, 20.0]))
@settings(max_examples=examples(40), deadline=None)
def test_output_stays_within_limits_for_any_input_stream(events, start_vel, acc_scale):
    vmax, amax = np.array(PROPS["max_vel"]), acc_scale * np.array(PROPS["max_acc"])
    h = make({"max_start_vel": start_vel, "max_acc": amax.tolist()}, start=False)
    # a BUFFER connection delivers every message of a burst
    feed = h.feeds["cmd_vel"]
    h.comp.cmd_vel.disconnect()
    connect(feed, h.comp.cmd_vel, ConnPolicy(type=ConnPolicy.BUFFER, size=8))
    assert h.comp.start()
    for gap, burst in events:
        h.step(gap)
        for c in burst:
            h.feed("cmd_vel", twist(*c))
        h.step()
    tail = math.ceil((PROPS["max_interval"] + max(vmax / amax)) / DT) + 2
    h.step(tail)
    v = np.array(h.outputs("out"))
    a = np.array(h.outputs("out_acc"))
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(a))
    assert np.all(np.abs(v) <= vmax)
    dv = np.abs(np.diff(np.vstack([np.zeros(3), v]), axis=0))
    assert np.all(dv <= amax * DT * (1 + 1e-9) + 1e-12)
    assert np.all(np.abs(a) <= amax * (1 + 1e-9))
    # references stopped: after max_interval and the ramp down, exactly zero
    np.testing.assert_array_equal(v[-1], [0.0, 0.0, 0.0])


SPECIAL = [0.0, -0.0, 1.0, -1.0, 1.8, -1.8, 5e-324, 1e300, -1e300]


@pytest.mark.parametrize("m", [[1.8, 1.0, 3.0], [5e-324, 0.5, 1e300]])
def test_the_target_is_numpys_clip_bit_for_bit(m):
    """The target is the command clipped to max_vel (written while running): the same
    bits as numpy's ``v.clip(-max_vel, max_vel)``, signed zeros included."""
    # exact on any CPU: a clip only compares and selects, it rounds nothing
    h = make({"max_start_vel": 1e308})
    h.comp.property("max_vel").set(m)
    for v in itertools.product(SPECIAL, repeat=3):
        h.feed("cmd_vel", twist(*v))
        h.step()
        expected = np.array(v).clip(-np.array(m), np.array(m))
        assert h.comp.target.dtype == expected.dtype and h.comp.target.tobytes() == expected.tobytes(), v


@pytest.mark.parametrize("prop, bad, text", [
    ("max_vel", [-0.0, 0.5, math.nan], "max_vel[0] = -0 must be positive"),
    ("max_vel", [1.8, 1.0, math.nan], "max_vel[2] = nan is not a finite number"),
    ("max_vel", [math.inf, 1.0, 3.0], "max_vel[0] = inf is not a finite number"),
    ("max_vel", [0.0, 0.0, 0.0], "max_vel[0] = 0 must be positive"),
    ("max_vel", [1.8, 1.0], "max_vel needs 3 entries (vx, vy, wz), got 2: [1.8, 1.0]"),
    ("max_acc", [0.7, 0.7, math.nan], "max_acc[2] = nan is not a finite number"),
    ("max_start_vel", math.inf, "max_start_vel = inf is not a finite number"),
    ("max_interval", -1.0, "max_interval = -1 must be positive"),
])
def test_a_bad_limit_written_while_running_is_refused_and_the_old_one_kept(prop, bad, text):
    """Issue 14.2: a NaN limit used to be accepted while running and switched the clamp
    off; now the write fails the statement that made it and the old limit stays."""
    h = make()
    old = h.comp.property(prop).get()
    stays = "[" + ", ".join(f"{x:g}" for x in old) + "]" if np.ndim(old) else repr(old)
    with pytest.raises(PropertyTypeError) as exc:
        h.comp.property(prop).set(bad)
    assert str(exc.value) == f"property uut.{text}: refused while uut runs; it stays {stays}"
    assert np.array_equal(np.asarray(h.comp.property(prop).get()), np.asarray(old))
    h.feed("cmd_vel", twist(0.1))  # a small first command starts the stream
    h.step()
    for _ in range(60):
        h.feed("cmd_vel", twist(9.0, -9.0, 9.0))
        h.step(5)
    np.testing.assert_array_equal(out(h), [1.8, -1.0, 3.0])  # still clamped by the old limits


def test_a_sample_that_is_not_a_twist_is_ignored_reported_once_and_the_output_written(caplog):
    h = make()
    h.feed("cmd_vel", twist(0.2))
    h.step(10)
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.feed("cmd_vel", "junk")
        h.step()
        h.feed("cmd_vel", Twist(linear=Vector3("x", 0.0, 0.0), angular=Vector3(0.0, 0.0, 0.0)))
        h.step()
    assert len(h.outputs("out")) == 12 and out(h)[0] == pytest.approx(0.7 * DT * 12)
    msgs = [r.getMessage() for r in caplog.records if "is not a Twist" in r.getMessage()]
    assert len(msgs) == 1 and msgs[0].startswith("uut: cmd_vel sample 'junk' is not a Twist; ignored")


def test_fields_of_other_number_types_give_the_reference_of_their_float_values():
    def run(field):
        h = make()
        for k in range(30):
            h.feed("cmd_vel", Twist(linear=Vector3(field(0.05 * k), field(-0.3), 0.0),
                                    angular=Vector3(0.0, 0.0, field(0.2))))
            h.step()
        return [s.tobytes() for s in h.outputs("out")] + [s.tobytes() for s in h.outputs("out_acc")]
    floats = run(float)
    assert run(np.float64) == floats
    assert run(lambda x: float(np.float32(x))) == run(np.float32)
    assert run(lambda x: int(x * 10)) == run(lambda x: float(int(x * 10)))
