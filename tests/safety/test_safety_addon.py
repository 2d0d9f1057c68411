"""sergio/safety_addon.ops beside the robot's own base scripts, which stay unchanged:
the faults their limits miss reach the safe state within 100 ms, and nothing trips in
normal driving or on a few lost frames.

Safe, at the boards: the robot's own BASE_Safety.enable false, the boards it enables
applied enable false, and the commands they drive zero.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sergio.testing import FaultSpec, Scenario
from sergio.testing.campaign import DANGER, NO_TRIP, assess

from safety_support import REACTION

SERGIO = Path(__file__).resolve().parents[2] / "sergio"
ROBOT = [SERGIO / "robot" / "soem.ops", SERGIO / "robot" / "base_controller.ops"]
ADDON = SERGIO / "safety_addon.ops"
DRIVE = SERGIO / "robot" / "drive_base_test.ops"
#: The base test rests 1 s, then ramps to 0.75 m/s in 1 s (thesis 2.4.2): at 2.2 s it moves at 0.75 m/s.
FAULT_AT = 2.2
RECORD = ["BASE_Addition.out", "BASE_Safety.enable", "ADDON_Interlock.tripped"]


def run(tmp_path, monkeypatch, faults=(), after=0.15, addon=True):
    monkeypatch.chdir(tmp_path)
    scripts = [*ROBOT, ADDON, DRIVE] if addon else [*ROBOT, DRIVE]
    sc = Scenario(*scripts, name="HARDWARE", record=RECORD if addon else RECORD[:2])
    sc.faults(faults)
    return sc.run(FAULT_AT + after)


@pytest.mark.parametrize("kind, target", [("wheel_blocked", "wheel1"), ("encoder_freeze", "wheel2"),
                                          ("motor_disconnected", "wheel3")])
def test_a_fault_the_robots_limits_miss_is_safe_within_100_ms(tmp_path, monkeypatch, kind, target):
    rec = run(tmp_path, monkeypatch, [FaultSpec(kind, target, FAULT_AT, 1.0)])
    out = assess(rec, kind, FAULT_AT, DANGER, safety="BASE_Safety", reaction=REACTION)
    assert not out.false_trip and out.detected, out
    assert out.t_safe_ms is not None and out.t_safe_ms <= REACTION * 1000, out
    trip = next(tr for tr in rec.trips if tr.safety == "BASE_Safety")
    assert "non-finite" in trip.reason                                    # the interlock's NaN
    cut = next(tr for tr in rec.trips if tr.safety == "ADDON_Interlock")
    assert cut.reason.startswith("check no_slip") and cut.t == trip.t     # in the same tick
    assert out.by.startswith("ADDON_Interlock (no_slip") and out.by.endswith("-> BASE_Safety")
    k = rec.index(trip.t)
    assert not rec.enable_of("BASE_Safety")[k:].any()                     # the part's Safety
    for slave in ("Slave_1001", "Slave_1002"):                             # the boards
        assert not rec.bus.enable[slave][k + 1:].any()
        assert np.all(rec.bus.currents[slave][k + 1:] == 0.0)              # commands zero


@pytest.mark.parametrize("frames", [0, 3])
def test_nothing_trips_in_normal_driving_or_on_three_lost_frames(tmp_path, monkeypatch, frames):
    faults = [FaultSpec("frame_loss", "bus", FAULT_AT, frames * 0.001)] if frames else []
    rec = run(tmp_path, monkeypatch, faults, after=1.0)
    out = assess(rec, f"{frames} frames", FAULT_AT if frames else None, NO_TRIP, safety="BASE_Safety")
    assert out.ok and rec.trips == [], rec.trips
    assert not np.nan_to_num(rec["ADDON_Interlock.tripped"]).any()


def test_without_the_addon_a_blocked_wheel_is_not_safe_within_100_ms(tmp_path, monkeypatch):
    """The weakness the add-on is for: the robot's own limits (errors after a 100 Hz
    filter, saturation for 1 s, motor temperature) take far longer, if they trip at all."""
    rec = run(tmp_path, monkeypatch, [FaultSpec("wheel_blocked", "wheel1", FAULT_AT, 1.0)], addon=False)
    out = assess(rec, "blocked", FAULT_AT, DANGER, safety="BASE_Safety", reaction=REACTION)
    assert not out.ok
