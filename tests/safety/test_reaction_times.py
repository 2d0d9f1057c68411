"""Faults that endanger people reach a safe state within 100 ms, measured at the boards.

Safe: the I/O boards the base Safety enables have applied enable false (so their
amplifiers give no current). The detection is the slip indicator ``w1 - w2 + w3 - w4``
of sergio/base.ops; without it the real wiring does not notice a lifted wheel at all.
"""
from __future__ import annotations

import csv

import numpy as np
import pytest

from sergio.testing import FaultSpec, Scenario
from sergio.testing.campaign import DANGER, assess

from safety_support import BASE_OPS, FAULT_AT, REACTION


@pytest.mark.parametrize("kind, target", [
    ("encoder_freeze", "wheel1"), ("wheel_blocked", "wheel2"),
    ("wheel_lifted", "wheel1"), ("motor_disconnected", "wheel4"),
])
def test_a_dangerous_fault_while_moving_is_safe_within_100_ms(base_sets, kind, target):
    sc = Scenario(BASE_OPS, sets=base_sets, record=["SlipIndicator.out"])
    sc.inject(FaultSpec(kind, target, FAULT_AT, 0.5))
    rec = sc.run(FAULT_AT + 0.12)
    out = assess(rec, kind, FAULT_AT, DANGER, reaction=REACTION)
    assert not out.false_trip, rec.trips
    assert out.detected and "slip" in out.by, out
    assert out.t_safe_ms is not None and out.t_safe_ms <= REACTION * 1000, out
    # from the cycle after the trip on, the amplifiers give nothing
    trip = rec.trips[0]
    k = rec.index(trip.t) + 1
    for slave in ("Slave_1001", "Slave_1002"):
        assert np.all(rec.bus.currents[slave][k:] == 0.0)
    # the run's log (Signal::Tracing of the controller) holds every tick up to the trip
    # and on until the supervisor (10 ms period) stops the controller
    with open(base_sets["Log.filename"], newline="") as fh:
        rows = list(csv.reader(fh))
    times = np.array([float(r[0]) for r in rows[1:]])
    assert rows[0][0] == "time" and times[0] == 0.0
    np.testing.assert_allclose(np.diff(times), 0.001, atol=1e-9)
    assert trip.t <= times[-1] <= trip.t + 0.011


def test_without_the_slip_indicator_a_lifted_wheel_goes_unnoticed(base_sets):
    # the real robot's wiring: error and saturation limits only (the bound switched off)
    sets = {**base_sets, "SlipCheck.bound_values": [1e9, 1e9]}
    sc = Scenario(BASE_OPS, sets=sets, record=["ErrorFilter.out", "SlipIndicator.out"])
    sc.inject("wheel_lifted", "wheel1", FAULT_AT, 0.5)
    rec = sc.run(FAULT_AT + 0.12)
    assert rec.trips == []
    k = rec.index(FAULT_AT)
    # the error the Safety sees stays far below its limit (1.0, 0.8, 1.0) ...
    assert np.nanmax(np.abs(rec["ErrorFilter.out"][k:])) < 0.1
    # ... while the indicator shows the wheel is not rolling on the floor
    assert np.nanmax(np.abs(rec["SlipIndicator.out"][k:, 0])) > 1.0
