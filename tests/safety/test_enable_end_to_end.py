"""End to end on the simulated robot: whenever a Safety's enable is false, every analog
and PWM output of its I/O boards is zero one cycle later (and the torso brakes hold),
checked at the boards for any faults, emergency presses, dashboard commands and
references.

One cycle: the boards take the enable the Safety wrote in the previous tick. The
exception is a lost frame: the boards keep their last commands until a frame arrives
(no watchdog), so the property counts from the first frame that arrives.
"""
from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings, strategies as st
from budget import examples

from sergio.testing import Scenario
from sergio.testing.strategies import (SERGIO_BASE_FAULTS, dashboard_sequences, emergency_sequences,
                                       fault_schedules, twist_streams)

from safety_support import BASE_OPS, TORSO_OPS

# heartbeat loss only shows after 1 s, longer than these runs
KINDS = {k: v for k, v in SERGIO_BASE_FAULTS.items() if k != "heartbeat_loss"}


def check_enable_reaches_the_boards(rec, safety: str = "Safety") -> None:
    enable = rec.enable_of(safety)
    bus = rec.bus
    boards = rec.enables[safety]
    assert boards, f"{safety}.enable drives no board"
    # the link: a board applies the enable of the tick before, unless the frame was lost
    for slave in boards:
        applied = bus.enable[slave]
        got = ~bus.lost[1:]
        np.testing.assert_array_equal(applied[1:][got], enable[:-1][got])
        # a disabled board drives no current
        assert np.all(bus.currents[slave][~applied] == 0.0)
    # the property itself
    assert rec.outputs_after_disable(safety).max() == 0.0


def check_brakes_hold_when_disabled(rec, safety: str = "Safety") -> None:
    # A RESTART from the dashboard stops and starts the Safety within one Supervisor
    # update: enable is false for that one tick only, and DigitalOuts (event-driven, DATA
    # connection) sees the true written after it. The amplifiers are off for that tick (see
    # check_enable_reaches_the_boards); a brake, which takes tens of ms to act, is not asked
    # to: it must hold once enable stays false for two ticks.
    off = ~rec.enable_of(safety)
    off = off[:-1] & off[1:]
    got = ~rec.bus.lost[2:]
    held = rec.brakes_applied(safety)
    bad = np.flatnonzero(off[:-1] & got & ~held[2:])
    assert bad.size == 0, f"brakes released at t = {rec.t[bad[:5] + 2]} s with {safety}.enable false"


@settings(max_examples=examples(3), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(faults=fault_schedules(KINDS, horizon=(0.05, 0.6), max_faults=3, max_duration=0.3),
       presses=emergency_sequences(horizon=(0.05, 0.6), max_presses=2, max_hold=0.2),
       commands=dashboard_sequences(parts=(1,), horizon=(0.05, 0.7), max_length=5),
       cmd_vel=st.one_of(st.none(), twist_streams(duration=0.7, max_gap=0.3)))
def test_base_boards_are_off_one_cycle_after_enable_goes_false(base_sets, faults, presses, commands, cmd_vel):
    sc = Scenario(BASE_OPS, sets=base_sets)
    sc.faults(faults)
    for line, t, hold in presses:
        sc.press(line, t, hold)
    for t, cmd in commands:
        sc.write(t, "Supervisor.dashboardCmd", cmd)
    if cmd_vel is not None:
        sc.publish_stream("/cmd_vel", cmd_vel)
    rec = sc.run(0.8)
    check_enable_reaches_the_boards(rec)


def test_a_trip_during_lost_frames_reaches_the_boards_with_the_first_frame_that_arrives(base_sets):
    sc = Scenario(BASE_OPS, sets=base_sets)
    sc.inject("frame_loss", "bus", 0.5, 0.02)
    sc.at(0.505, 'Supervisor.StopBodyPart("base")')   # the Safety stops: enable false
    rec = sc.run(0.55)
    enable, applied = rec.enable_of("Safety"), rec.bus.enable["Slave_1001"]
    k_off = rec.index(0.505)
    assert not enable[k_off] and enable[k_off - 1]
    # while the frames are lost the board keeps enable and its last commands ...
    assert np.all(applied[k_off:rec.index(0.52)])
    assert np.all(np.abs(rec.bus.currents["Slave_1001"][k_off:rec.index(0.52)]).max(axis=1) > 0)
    # ... and switches off with the first frame that arrives
    assert not applied[rec.index(0.52)]
    check_enable_reaches_the_boards(rec)


@settings(max_examples=examples(2), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(faults=fault_schedules({"encoder_jump": ["legs", "trunk"], "motor_disconnected": ["legs", "trunk"],
                               "frame_loss": ["bus"], "emergency_pressed": ["ebutton1", "ebutton2"],
                               "encoder_freeze": ["legs", "trunk"]},
                              horizon=(0.95, 1.25), max_faults=2, max_duration=0.2),
       commands=dashboard_sequences(parts=(1,), horizon=(0.95, 1.3), max_length=4))
def test_torso_boards_are_off_and_brakes_hold_when_enable_is_false(tmp_path, faults, commands):
    sc = Scenario(TORSO_OPS, sets={"Log.filename": str(tmp_path / "torso_log.csv")})
    sc.faults(faults)
    for t, cmd in commands:
        sc.write(t, "Supervisor.dashboardCmd", cmd)
    rec = sc.run(1.3)
    check_enable_reaches_the_boards(rec)
    check_brakes_hold_when_disabled(rec)
