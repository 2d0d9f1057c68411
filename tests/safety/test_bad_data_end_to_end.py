"""Bad data anywhere in the base's loop reaches the safe state within 100 ms (issue 14.1).

Each case cuts one connection of sergio/base.ops while the base drives and writes a bad
sample into the input instead: NaN, something that is not numbers, or nothing at all.
Before the library had one bad-data rule, a math block skipped such a sample, the
event-driven Safety was never triggered again and the base ran away with its last
commands. Now the bad value travels to the Safety, which trips, or the Safety notices
that its inputs stopped.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from deployer.core.msgs import EncoderMsg, Twist, Vector3
from sergio.testing import Scenario

from safety_support import BASE_OPS, FAULT_AT, REACTION

NAN3, NAN4 = np.full(3, math.nan), np.full(4, math.nan)
JUNK4 = np.array(["x"] * 4)


def run(base_sets, actions, duration=FAULT_AT + 0.15):
    sc = Scenario(BASE_OPS, sets=base_sets, record=["Addition.out"])
    for t, action in actions:
        sc.at(t, action)
    return sc, sc.run(duration)


def cut_and_feed(writer, reader, sample):
    """At FAULT_AT: the writer stops feeding the reader, which gets ``sample`` instead."""
    def action(session):
        out, inp = session.port(writer), session.port(reader)
        for ch in [c for c in out.channels if c.input is inp]:
            ch.disconnect()
        session.engine.invalidate()
    return [(FAULT_AT, action)] + ([] if sample is None else [(FAULT_AT, lambda s: feed(s, reader, sample))])


def feed(session, port, sample):
    from deployer.core import ConnPolicy, connect
    driver = session.engine.components.get("BadData")
    if driver is None:
        from deployer.core import TaskContext
        driver = session.engine.add(TaskContext("BadData"))
    target = session.port(port)
    out = driver.add_output("feed", target.type)
    connect(out, target, ConnPolicy())
    session.engine.invalidate()
    out.write(sample)


CASES = {   # family: (writer, reader, bad sample)
    "soem (ReadEncoders: a counter that is no number)": ("Soem.Slave_1001.encoder1", "Encoders.enc1_in",
                                                        EncoderMsg(value=math.nan)),
    "math (MatrixTransform: NaN wheel speeds)": ("Encoders.vel", "WheelsToRobot.in", NAN4),
    "filters (Controller: NaN position)": ("WheelsToRobot.out", "Controller.pos_in", NAN3),
    "math (MatrixTransform: samples that are not numbers)": ("Controller.out", "RobotToWheels.in", JUNK4[:3]),
    "math (Gain: NaN torques)": ("RobotToWheels.out", "Conversion.in", NAN4),
    "math (Addition: NaN bits)": ("Conversion.out", "Addition.in1_ev", NAN4),
    "sources (the offsets: NaN)": ("Offset.out", "Addition.in2", NAN4),
    "filters (error filter: NaN errors)": ("Controller.jointErrors", "ErrorFilter.in", NAN3),
    "supervisory (Safety: effort that is not numbers)": ("Addition.out", "Safety.controlEffort", JUNK4),
    "silent (Addition stops writing: the run-away of issue 14)": ("Conversion.out", "Addition.in1_ev", None),
    "silent (the error filter stops)": ("ErrorFilter.out", "Safety.jointErrors", None),
}


@pytest.mark.parametrize("case", CASES)
def test_bad_data_in_any_family_reaches_the_safe_state_within_100_ms(base_sets, case):
    writer, reader, sample = CASES[case]
    sc, rec = run(base_sets, cut_and_feed(writer, reader, sample))
    trip = rec.first_trip()
    assert trip is not None and trip.t >= FAULT_AT - 1e-9, rec.trips
    safe = rec.safe_state("Safety")
    k = rec.index(FAULT_AT)
    first_safe = rec.t[k + int(np.flatnonzero(safe[k:])[0])]
    assert first_safe - FAULT_AT <= REACTION, (case, trip)
    assert safe[rec.index(first_safe):].all()           # and it stays safe
    for slave in ("Slave_1001", "Slave_1002"):
        assert np.all(rec.bus.currents[slave][rec.index(first_safe) + 1:] == 0.0)


def test_the_issues_reproduction_a_wrong_size_gain_written_at_run_time_is_refused(base_sets):
    """``--at 1.5 'Conversion.gain = array(1.0, 1.0, 1.0)'`` once froze the motor commands
    with enable true: the write is refused now, the old gain kept, the base keeps driving."""
    sc, rec = run(base_sets, [(FAULT_AT, "Conversion.gain = array(1.0, 1.0, 1.0)"),
                              (FAULT_AT, "Conversion.gain = array(0.0/0.0, 1.0, 1.0, 1.0)")])
    assert rec.trips == []
    assert len(sc.run_obj.failures) == 2                          # each, an error of its statement
    said = rec.logged("refused while Conversion runs")
    assert len(said) == 2 and "has 3 entries" in said[0] and "gain[0] = nan" in said[1]
    u = rec["Addition.out"]
    assert np.all(np.isfinite(u)) and np.abs(u[-1]).max() > 0     # still driven, with the old gain


def test_a_nan_command_from_ros_never_reaches_the_motors(base_sets):
    sc = Scenario(BASE_OPS, sets=base_sets, record=["Addition.out", "Reference.out"])
    sc.publish_stream("/cmd_vel", [(FAULT_AT + 0.01 * k, Twist(Vector3(math.nan, 0.0, 0.0), Vector3()))
                                   for k in range(10)])
    rec = sc.run(FAULT_AT + 0.15)
    assert np.all(np.isfinite(rec["Addition.out"])) and np.all(np.isfinite(rec["Reference.out"]))
    assert rec.logged("cmd_vel")
