"""The reference generators never leave their limits, whatever the stream: the users'
strategies of sergio.testing.strategies (gaps, bursts, out-of-range and NaN/inf values)
against ROS::ReadTwistMsg and SOURCES::ReferenceGenerator, run in the test harness.

Beyond the components' own tests this checks, at every silence inside a stream (not
just at its end), that the reference comes to rest: ReadTwistMsg's output is exactly
zero once no valid command came for max_interval plus the ramp down; the
ReferenceGenerator's velocity is exactly zero after its last goal plus the profile time.
"""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings, strategies as st
from budget import examples

from blocks.ros.read_twist_msg import ReadTwistMsg
from blocks.sources.reference_generator import ReferenceGenerator
from sergio.testing.strategies import signal_vectors, twist_streams
from deployer.core import ConnPolicy, connect
from deployer.testing import Harness

DT = 0.01
VMAX, AMAX, INTERVAL = np.array([1.8, 1.0, 3.0]), np.array([0.7, 0.7, 2.0]), 0.2


def finite(msg) -> bool:
    return all(math.isfinite(v) for v in (msg.linear.x, msg.linear.y, msg.angular.z))


@settings(max_examples=examples(25), deadline=None)
@given(stream=twist_streams(max_vel=VMAX, duration=4.0, period=DT, max_gap=1.0),
       start_vel=st.sampled_from([0.7, 10.0]))
def test_read_twist_msg_stays_in_its_limits_and_stops_in_every_silence(stream, start_vel):
    props = {"max_start_vel": start_vel, "max_vel": VMAX.tolist(), "max_acc": AMAX.tolist(),
             "max_interval": INTERVAL}
    h = Harness(ReadTwistMsg, props, period=DT, tick=DT, start=False)
    feed = h.feeds["cmd_vel"]
    h.comp.cmd_vel.disconnect()          # a BUFFER connection delivers every message of a burst
    connect(feed, h.comp.cmd_vel, ConnPolicy(type=ConnPolicy.BUFFER, size=16))
    assert h.comp.start()
    n = int(round(5.5 / DT))
    by_tick: dict[int, list] = {}
    for t, msg in stream:
        by_tick.setdefault(int(round(t / DT)), []).append(msg)
    last_valid = -math.inf
    rest = INTERVAL + float(np.max(VMAX / AMAX)) + 3 * DT   # timeout, then the ramp down
    out = []
    for k in range(n):
        for msg in by_tick.get(k, []):
            h.feed("cmd_vel", msg)
            if finite(msg):
                last_valid = k * DT
        h.step()
        v = np.asarray(h.output("out"))
        out.append(v)
        assert np.all(np.isfinite(v)) and np.all(np.abs(v) <= VMAX)
        if k * DT - last_valid > rest:
            np.testing.assert_array_equal(v, 0.0, err_msg=f"t = {k * DT:.2f} s, last command at {last_valid}")
    dv = np.abs(np.diff(np.vstack([np.zeros(3), out]), axis=0))
    assert np.all(dv <= AMAX * DT * (1 + 1e-9) + 1e-12)


GEN = {"vector_size": 2, "number_of_inports": 1, "inport_sizes": [2], "InterpolatorDt": 0.001,
       "minPosition": [0.259, 0.360], "maxPosition": [0.394, 0.456],
       "maxVelocity": [0.24, 0.12], "maxAcceleration": [2.4, 0.6]}


@settings(max_examples=examples(10), deadline=None)
@given(goals=st.lists(st.tuples(st.integers(0, 400), signal_vectors(2, bound=1.0, wild_weight=0.2)),
                      min_size=1, max_size=8))
def test_reference_generator_stays_in_its_limits_and_comes_to_rest_after_the_last_goal(goals):
    lo, hi = np.array(GEN["minPosition"]), np.array(GEN["maxPosition"])
    vmax, amax = np.array(GEN["maxVelocity"]), np.array(GEN["maxAcceleration"])
    h = Harness(ReferenceGenerator, GEN, period=0.001, start=False)
    h.feed("initial_pos", np.array([0.30, 0.40]))
    assert h.comp.start()
    last_goal = 0
    k = 0
    for gap, goal in goals:
        h.step(gap)
        k += gap
        h.feed("posin1", goal)
        last_goal = k
    # the longest profile from anywhere in range to anywhere, at rest at both ends
    settle = int(np.max((hi - lo) / vmax + 2 * vmax / amax) / 0.001) + 10
    h.step(settle)
    pos, vel, acc = (np.array(h.outputs(p)) for p in ("posout", "velout", "accout"))
    for a in (pos, vel, acc):
        assert np.all(np.isfinite(a))
    assert np.all(np.abs(vel) <= vmax * (1 + 1e-9)) and np.all(np.abs(acc) <= amax * (1 + 1e-9))
    assert np.all(pos >= lo - 1e-9) and np.all(pos <= hi + 1e-9)
    assert len(vel) > last_goal
    np.testing.assert_array_equal(vel[-1], 0.0)
    np.testing.assert_array_equal(pos[-1], pos[-2])   # at rest, holding
