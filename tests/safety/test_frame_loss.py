"""Bursts of up to 3 lost frames never trip (the real system debounced them), and what
they do to the errors stays well inside the limits."""
from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from budget import examples

from sergio.testing import FaultSpec, Scenario
from sergio.testing.campaign import deviation
from sergio.testing.strategies import frame_loss_schedules

from safety_support import BASE_OPS

LIMITS = np.array([1.0, 0.8, 1.0])   # Safety.maxJointErrors of sergio/base.ops


def run(sets: dict, faults: list[FaultSpec], duration: float):
    sc = Scenario(BASE_OPS, sets=sets, record=["ErrorFilter.out", "Addition.out"])
    sc.faults(faults)
    return sc.run(duration)


def test_bursts_of_one_two_and_three_frames_do_not_trip_and_barely_move_the_errors(base_sets):
    bursts = [FaultSpec("frame_loss", "bus", t, k * 0.001) for t, k in ((0.3, 1), (0.4, 2), (0.5, 3))]
    rec = run(base_sets, bursts, 0.6)
    base = run(base_sets, [], 0.6)
    assert rec.trips == [] and base.trips == []
    assert np.flatnonzero(rec.bus.lost).tolist() == [300, 400, 401, 500, 501, 502]
    for f in bursts:
        # what the burst did to the error the Safety checks, against the same run without it
        de = deviation(rec, base, "ErrorFilter.out", f.start, 0.1)
        assert np.all(de < 0.05 * LIMITS), (f.describe(), de)


@settings(max_examples=examples(3), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(frame_loss_schedules(max_frames=3, max_bursts=4, start=0.1, min_gap=5, max_gap=150))
def test_any_schedule_of_short_bursts_does_not_trip(base_sets, bursts):
    end = bursts[-1].start + bursts[-1].duration + 0.02
    rec = run(base_sets, bursts, end)
    assert rec.trips == [], (bursts, rec.trips)
    assert rec.bus.lost.sum() == round(sum(f.duration for f in bursts) / 0.001)


def test_a_long_loss_is_ended_by_the_boards_watchdog_after_a_tenth_of_a_second(base_sets):
    """The Safety sees the loss (its bus-fed inputs go stale) but its enable cannot reach
    the boards while no frame does; the boards' own watchdog (sergio/bus.yaml) ends it."""
    sc = Scenario(BASE_OPS, sets=base_sets)
    sc.inject("frame_loss", "bus", 0.3, 0.3)
    rec = sc.run(0.7)
    on, currents = rec.bus.enable["Slave_1001"], np.abs(rec.bus.currents["Slave_1001"]).max(axis=1)
    k0, k_dog = rec.index(0.3), rec.index(0.4)
    trip = next(tr for tr in rec.trips if tr.safety == "Safety")
    assert 0.3 < trip.t <= 0.32                                        # ten periods of silence
    assert np.all(on[k0:k_dog]) and np.all(currents[k0:k_dog] > 0)   # the last commands, held
    assert not np.any(on[k_dog + 1:]) and np.all(currents[k_dog + 1:] == 0.0)   # then off, latched
