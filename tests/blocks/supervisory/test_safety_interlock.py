"""SUPERVISORY::SafetyInterlock: the signal passes while every check holds; a failed check
(or a silent input) sends NaN, latched until a start, so the Safety downstream trips."""
import logging
import math

import numpy as np
import pytest

from blocks.supervisory.safety import Safety
from blocks.supervisory.safety_interlock import SafetyInterlock
from deployer.core import Activity, ConnPolicy, Engine, Output, TaskContext, connect
from deployer.core.errors import PropertyTypeError
from deployer.core.msgs import Bool
from deployer.testing import Harness

E = np.array([0.1, -0.2, 0.3, 0.0])


def make(checks=("no_slip",), **kw):
    return Harness(SafetyInterlock, {"vector_size": 3, "checks": list(checks)}, **kw)


def tick(h, e=E, **checks):
    for name, v in checks.items():
        h.feed(name, Bool(data=v))
    if e is not None:
        h.feed("in", np.asarray(e, dtype=float))
    h.step()
    return h.output("out"), h.output("tripped")


def test_passes_the_first_vector_size_elements_while_the_checks_hold():
    h = make()
    out, tripped = tick(h, no_slip=True)
    np.testing.assert_array_equal(out, E[:3])     # the 4-channel error filter's extra element
    assert tripped is False
    for _ in range(20):
        out, tripped = tick(h, no_slip=True)
    assert tripped is False and np.all(np.isfinite(out))


def test_false_before_the_first_true_is_not_ready_not_a_failure():
    h = make()
    for _ in range(5):
        assert tick(h, no_slip=False)[1] is False
    tick(h, no_slip=True)
    out, tripped = tick(h, no_slip=False)
    assert tripped is True and np.isnan(out).all()
    assert h.comp.trip_reason == "check no_slip delivered false"


def test_latched_until_the_next_start(caplog):
    h = make()
    tick(h, no_slip=True)
    with caplog.at_level(logging.ERROR, logger="deployer"):
        tick(h, no_slip=False)
        for _ in range(5):
            out, tripped = tick(h, no_slip=True)
    assert tripped is True and np.isnan(out).all()
    assert len([r for r in caplog.records if "interlock tripped" in r.getMessage()]) == 1
    h.comp.stop()
    assert h.comp.start()
    out, tripped = tick(h, no_slip=True)
    assert tripped is False and np.all(np.isfinite(out))


def test_a_silent_check_cuts_after_ten_of_its_periods():
    h = make()
    for _ in range(10):
        tick(h, no_slip=True)
    for k in range(1, 20):
        out, tripped = tick(h)                  # `in` keeps coming, the check stopped
        if tripped:
            break
    assert k == 11 and h.comp.trip_reason.startswith("no new no_slip for 0.011 s")


def test_a_check_that_never_says_true_cuts_after_ten_periods_of_in():
    h = make()
    for k in range(1, 30):
        out, tripped = tick(h)                  # its source is not running
        if tripped:
            break
    assert h.comp.trip_reason == "check no_slip never said true since the start" and k == 12


def test_fewer_elements_than_it_passes_cut_as_the_safety_would_trip():
    h = make()
    tick(h, no_slip=True)
    out, tripped = tick(h, e=[0.1, 0.2], no_slip=True)
    assert tripped and np.isnan(out).all()
    assert h.comp.trip_reason == "in delivered fewer than vector_size = 3 values"


def test_structural_properties_cannot_change_while_running_and_start_needs_connections():
    h = make()
    with pytest.raises(PropertyTypeError, match="cannot change while uut runs"):
        h.comp.property("checks").set(["other"])
    h2 = make(start=False)
    h2.comp.port("no_slip").disconnect()
    assert not h2.comp.start() and "check input no_slip is not connected" in h2.comp.last_error


class _Source(TaskContext):
    errors = Output("doubles", size=4)
    effort = Output("doubles", size=1)
    ok = Output("std_msgs/Bool")

    def configure_hook(self):
        self.good = True
        return True

    def update_hook(self):
        self.errors.write(E.copy())
        self.effort.write(np.zeros(1))
        self.ok.write(Bool(data=self.good))


def test_a_cut_trips_the_configured_safety_in_the_same_tick():
    """The add-on's use: re-route the Safety's joint errors through the interlock."""
    eng = Engine()
    src, lock, safety = (eng.add(c) for c in (_Source("Src"), SafetyInterlock("Lock"), Safety("Safety")))
    eng.set_activity(src, Activity(0.001))
    for k, v in {"NJ": 3, "NM": 1, "maxJointErrors": [1.0, 1.0, 1.0], "motorSaturations": [10.0]}.items():
        safety.property(k).set(v)
    lock.property("vector_size").set(4)
    lock.property("checks").set(["no_slip"])
    assert src.configure() and lock.configure() and safety.configure()
    connect(src.port("errors"), safety.port("jointErrors"), ConnPolicy())   # the robot's wiring
    connect(src.port("effort"), safety.port("controlEffort"), ConnPolicy())
    safety.port("jointErrors").disconnect()                                 # the add-on's
    connect(src.port("errors"), lock.port("in"), ConnPolicy())
    connect(lock.port("out"), safety.port("jointErrors"), ConnPolicy())
    connect(src.port("ok"), lock.port("no_slip"), ConnPolicy())
    assert src.start() and lock.start() and safety.start()
    for _ in range(5):
        eng.step()
    assert safety.port("enable").last is True
    src.good = False
    t_cut = eng.now()
    eng.step()
    assert safety.tripped and safety.port("enable").last is False
    assert lock.port("tripped").last is True and math.isclose(eng.now() - t_cut, 0.001)
    assert "non-finite" in safety.trip_reason


# -- the rules against an independent model, on random streams ------------------------------
from hypothesis import given, settings, strategies as st  # noqa: E402

from arrival_model import ArrivalModel  # noqa: E402
from budget import examples  # noqa: E402


class Model(ArrivalModel):
    """The interlock's documented rules, written out again."""

    def __init__(self):
        self.start()

    def start(self):
        self.tripped, self.armed, self.in_since = False, False, None
        self.reset_arrivals()

    def step(self, t, e, check):
        ran = e is not None or check is not None
        for name, v in (("no_slip", check), ("in", e)):
            if v is not None:
                self.arrive(name, t)
        if e is not None and self.in_since is None:
            self.in_since = t
        if check is True:
            self.armed = True
        elif check is False and self.armed:
            self.tripped = True
        if not self.tripped and ran and not self.armed and "in" in self.period \
                and t - self.in_since > 10 * self.period["in"] + 1e-9:
            self.tripped = True                # a check that never said true
        if not self.tripped:
            self.tripped = self.stale(t, 10)
        return self.tripped


segment = st.tuples(st.one_of(st.none(), st.just(True)),        # a new `in` sample or none
                    st.one_of(st.none(), st.just(True), st.just(False)),
                    st.integers(0, 15),                           # 0: restart first
                    st.integers(1, 14))                           # repeated this many ticks


@settings(max_examples=examples(60), deadline=None)
@given(st.lists(segment, min_size=1, max_size=20))
def test_random_streams_cut_exactly_when_the_rules_say(segments):
    h = make()
    model = Model()
    for e, check, restart, repeat in segments:
        if restart == 0:
            h.comp.stop()
            assert h.comp.start()
            model.start()
        for _ in range(repeat):
            t = h.engine.now()
            if check is not None:
                h.feed("no_slip", Bool(data=check))
            if e is not None:
                h.feed("in", E.copy())
            h.step()
            tripped = model.step(t, e, check)
            assert h.comp.tripped == tripped
            if e is not None:
                out = h.output("out")
                assert np.isnan(out).all() if tripped else np.array_equal(out, E[:3])
