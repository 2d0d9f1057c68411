"""SUPERVISORY::Safety: trips exactly when its rules say, and stays tripped until restarted."""
import logging
import math

import numpy as np
import pytest
from hypothesis import event, given, settings, strategies as st
from arrival_model import ArrivalModel
from budget import examples

from blocks.supervisory.safety import Safety
from deployer.core import Activity, ConnPolicy, Engine, Input, Output, State, TaskContext, connect
from deployer.core.msgs import Bool
from deployer.testing import Harness

MAXE = [1.0, 0.8]
SAT = [2000.0, 1000.0]
TSAT = 0.005   # five 1 ms ticks


#: Ticks of steady samples after which the Safety knows both inputs' period (the first
#: interval after a start is not counted, then three that agree): it enables from then on.
WARM = 5


def make(extras=(), period=0.001, warm=True, **kw):
    """A started Safety; ``warm``: fed WARM ticks of good samples, so it is ready."""
    props = {"Nj": 2, "Nm": 2, "maxJointErrors": MAXE, "motorSaturations": SAT,
             "maxConSatTime": TSAT, "additional_safeties": list(extras)}
    h = Harness(Safety, props, period=period, **kw)
    if warm and h.configured and getattr(h, "started", False):
        for _ in range(WARM):
            tick(h, OK_E, OK_U)
    return h


def tick(h, e=None, u=None, **extras):
    if e is not None:
        h.feed("jointErrors", np.asarray(e, dtype=float))
    if u is not None:
        h.feed("controlEffort", np.asarray(u, dtype=float))
    for name, v in extras.items():
        h.feed(name, Bool(data=v))
    h.step()
    return h.output("enable"), h.output("error")


OK_E, OK_U = [0.1, 0.1], [10.0, 10.0]


# -- the declared interface ---------------------------------------------------------------
def test_interface_and_aliases():
    h = Harness(Safety, {"NJ": 1, "NM": 1, "maxJointErrors": [1.0], "motorSaturations": [5.0]},
                period=0.001)
    assert h.comp.Nj == 1 and h.comp.Nm == 1 and h.started
    assert h.comp.port("controlEffort").event and not h.comp.port("jointErrors").event
    assert h.comp.port("jointErrors").size == 1
    assert h.comp.type_name == "SUPERVISORY::Safety"


def test_additional_safeties_make_bool_inputs_at_configure():
    h = make(extras=("thermistor", "calipher_init"))
    for name in ("thermistor", "calipher_init"):
        assert h.comp.port(name).type == "std_msgs/Bool"
    h.comp.stop()
    h.comp.cleanup()
    assert "thermistor" not in h.comp.ports


@pytest.mark.parametrize("change, words", [
    ({"maxJointErrors": [1.0]}, ["maxJointErrors", "1 entry", "Nj is 2"]),
    ({"motorSaturations": [1.0, 2.0, 3.0]}, ["motorSaturations", "3 entries", "Nm is 2"]),
    ({"maxConSatTime": -1.0}, ["maxConSatTime", "-1"]),
    ({"maxJointErrors": [1.0, -0.5]}, ["maxJointErrors", "-0.5"]),
    ({"Nj": -1, "maxJointErrors": []}, ["Nj", "-1"]),
    ({"additional_safeties": ["enable"]}, ["additional_safeties", "enable"]),
])
def test_bad_configuration_names_component_property_and_value(change, words):
    props = {"Nj": 2, "Nm": 2, "maxJointErrors": MAXE, "motorSaturations": SAT,
             "maxConSatTime": TSAT, **change}
    h = Harness(Safety, props, name="BaseSafety")
    assert not h.configured
    assert h.comp.last_error.startswith("BaseSafety:")
    for w in words:
        assert w in h.comp.last_error


def test_start_fails_when_an_input_is_not_connected():
    for port in ("jointErrors", "controlEffort", "extra"):
        h = make(extras=("extra",), start=False)
        h.comp.port(port).disconnect()
        assert not h.comp.start()
        assert port in h.comp.last_error


# -- the rules, one by one ---------------------------------------------------------------
def test_joint_error_trips_on_the_fourth_consecutive_sample_not_the_third():
    h = make()
    assert tick(h, OK_E, OK_U) == (True, False)
    for _ in range(3):
        assert tick(h, [1.01, 0.0], OK_U) == (True, False)
    assert tick(h, [-1.01, 0.0], OK_U) == (False, True)
    assert "joint error 1" in h.comp.trip_reason


def test_a_sample_within_bounds_restarts_the_count_and_equal_is_within():
    h = make()
    for e in ([0, 0.9], [0, 0.9], [0, 0.9], [0, 0.8], [0, 0.9], [0, 0.9], [0, 0.9]):
        assert tick(h, e, OK_U) == (True, False)


def test_a_stale_joint_error_sample_is_not_counted_again():
    h = make()
    assert tick(h, [5.0, 0.0], OK_U) == (True, False)
    for _ in range(10):   # no new jointErrors: the periodic safety sees OldData
        assert tick(h, None, OK_U) == (True, False)
    for _ in range(2):
        assert tick(h, [5.0, 0.0], OK_U) == (True, False)
    assert tick(h, [5.0, 0.0], OK_U) == (False, True)


def test_saturation_trips_after_maxConSatTime_of_continuous_saturation():
    h = make()
    tick(h, OK_E, OK_U)
    for _ in range(5):     # t0 .. t0 + 4 ms
        assert tick(h, OK_E, [0.0, 1000.0]) == (True, False)
    assert tick(h, OK_E, [0.0, -1000.0]) == (False, True)   # t0 + 5 ms
    assert "control effort 2" in h.comp.trip_reason


def test_an_unsaturated_sample_ends_the_saturation_run():
    h = make()
    for _ in range(3):
        for _ in range(5):
            assert tick(h, OK_E, [2000.0, 0.0]) == (True, False)
        assert tick(h, OK_E, [1999.0, 0.0]) == (True, False)


def test_saturation_time_is_the_engine_clock_not_the_sample_count():
    h = make()
    assert tick(h, OK_E, [2000.0, 0.0]) == (True, False)
    h.step(4)              # no effort samples for 4 ms: the run is not interrupted
    assert tick(h, OK_E, [2000.0, 0.0]) == (False, True)


def test_zero_maxConSatTime_trips_on_the_first_saturated_sample():
    h = Harness(Safety, {"Nj": 0, "Nm": 1, "motorSaturations": [1.0], "maxConSatTime": 0.0})
    h.feed("controlEffort", np.array([1.0]))
    h.step()
    assert h.output("enable") is False and h.output("error") is True


@pytest.mark.parametrize("e, u", [([math.nan, 0.0], OK_U), ([0.0, math.inf], OK_U),
                                  (OK_E, [0.0, math.nan]), (OK_E, [-math.inf, 0.0])])
def test_nan_or_inf_trips_at_once(e, u):
    h = make()
    tick(h, OK_E, OK_U)
    assert tick(h, e, u) == (False, True)
    assert "non-finite" in h.comp.trip_reason


@pytest.mark.parametrize("e, u, port", [([0.0], OK_U, "jointErrors"),
                                        (OK_E, [0.0], "controlEffort")])
def test_fewer_elements_than_checked_trip_and_say_so(caplog, e, u, port):
    h = make()
    with caplog.at_level(logging.ERROR, logger="deployer"):
        assert tick(h, e, u) == (False, True)
    assert h.comp.state == State.Running
    assert h.comp.trip_reason == f"{port} delivered 1 values, fewer than {'Nj' if port == 'jointErrors' else 'Nm'} = 2"
    assert any(port in r.message and "uut" in r.message for r in caplog.records)


def test_extra_elements_are_not_checked_and_reported_once(caplog):
    # SERGIO's base: a 4-channel error filter feeds a Safety with Nj = 3 (interface page)
    h = make()
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for _ in range(5):
            assert tick(h, [0.1, 0.1, 99.0, math.nan], [10.0, 10.0, 5000.0]) == (True, False)
    said = [r.getMessage() for r in caplog.records if "extra elements are ignored" in r.getMessage()]
    assert len(said) == 2
    assert any("jointErrors received 4 values where 2 are expected" in m for m in said)
    assert any("controlEffort received 3 values where 2 are expected" in m for m in said)
    assert tick(h, [0.1, 0.1, 0.0], [math.nan, 0.0, 0.0]) == (False, True)   # the checked ones are


def test_additional_safety_enables_once_true_and_then_trips_on_false():
    h = make(extras=("init",))
    assert tick(h, OK_E, OK_U) == (False, False)        # waiting: no data from init yet
    assert tick(h, OK_E, OK_U, init=False) == (False, False)   # "not initialised yet"
    assert tick(h, OK_E, OK_U, init=True) == (True, False)
    assert tick(h, OK_E, OK_U) == (True, False)         # armed; old data is not looked at again
    assert tick(h, OK_E, OK_U, init=False) == (False, True)
    assert "init" in h.comp.trip_reason


def test_a_restart_disarms_the_additional_safeties():
    h = make(extras=("init",))
    tick(h, OK_E, OK_U, init=True)
    h.comp.stop()
    h.comp.start()
    for _ in range(WARM):
        assert tick(h, OK_E, OK_U) == (False, False)
    assert tick(h, OK_E, OK_U, init=False) == (False, False)  # re-initialising: no trip
    assert tick(h, OK_E, OK_U, init=True) == (True, False)


def test_enable_waits_until_both_inputs_show_a_steady_period():
    h = make(warm=False)
    for _ in range(10):                                 # efforts alone: not ready
        assert tick(h, None, OK_U) == (False, False)
    for k in range(1, WARM + 1):                        # the first jointErrors interval is not
        assert tick(h, OK_E, OK_U) == (k == WARM, False)   # counted, then three must agree


def test_a_chain_that_delivered_once_and_stopped_never_enables():
    h = make(warm=False)
    tick(h, OK_E, OK_U)
    for _ in range(200):
        assert tick(h) == (False, False)


def test_latched_until_the_next_start_which_clears_it():
    h = make()
    tick(h, [math.nan, 0.0], OK_U)
    for _ in range(20):
        assert tick(h, OK_E, OK_U) == (False, True)
    h.comp.stop()
    assert h.output("enable") is False
    assert h.comp.start()
    for k in range(1, WARM + 1):
        assert tick(h, OK_E, OK_U) == (k == WARM, False)
    assert not h.comp.tripped and h.comp.trip_reason == ""


def test_stop_writes_enable_false():
    h = make()
    tick(h, OK_E, OK_U)
    h.comp.stop()
    assert h.output("enable") is False and h.output("error") is False


def test_event_driven_it_runs_on_control_effort():
    h = make(period=0.0, warm=False)
    h.feed("jointErrors", np.array(OK_E))
    h.step()
    assert h.output("enable") is None    # not triggered yet
    assert tick(h, None, OK_U) == (False, False)


class _Loop(TaskContext):
    """A controller stand-in: writes jointErrors that depend on its enable input."""
    enable = Input("bool")
    jointErrors = Output("doubles", size=2)
    out = Output("doubles", size=2)

    def update_hook(self):
        status, en = self.enable.read()
        self.jointErrors.write(np.array([0.0, 0.0]))
        self.out.write(np.array([1.0, 1.0]) if en else np.zeros(2))


def test_it_closes_the_enable_loop_back_to_the_controller_without_an_algebraic_loop():
    eng = Engine()
    ctrl, safety = eng.add(_Loop("Controller")), eng.add(Safety("Safety"))
    eng.set_activity(ctrl, Activity(0.001))
    for k, v in {"Nj": 2, "Nm": 2, "maxJointErrors": MAXE, "motorSaturations": SAT}.items():
        safety.property(k).set(v)
    assert safety.configure() and ctrl.configure()
    connect(ctrl.port("jointErrors"), safety.port("jointErrors"), ConnPolicy())
    connect(ctrl.port("out"), safety.port("controlEffort"), ConnPolicy())
    connect(safety.port("enable"), ctrl.port("enable"), ConnPolicy())
    eng.check_loops()
    assert safety.start() and ctrl.start()
    for _ in range(5):
        eng.step()
    assert safety.port("enable").last is True


# -- the rules against an independent model, on random streams ------------------------------
class Model(ArrivalModel):
    """The documented rules, written out again."""

    def __init__(self, extras):
        self.extras = extras
        self.seen_e = self.seen_u = False
        self.start()

    def start(self):
        self.tripped = False
        self.counts = [0, 0]
        self.since = [None, None]
        self.armed = set()
        self.reset_arrivals()

    def step(self, t, e, u, extra):
        for name, v in (("extra", extra.get("extra")), ("jointErrors", e), ("controlEffort", u)):
            if v is not None:
                self.arrive(name, t)
        for n, v in extra.items():
            if v is True:
                self.armed.add(n)
            elif v is False and n in self.armed:
                self.tripped = True
        if e is not None:   # fewer than 2 elements trip; more: the first 2 are checked
            self.seen_e = True
            e = e[:2]
            if len(e) != 2 or not all(math.isfinite(x) for x in e):
                self.tripped = True
            else:
                for i in range(2):
                    self.counts[i] = self.counts[i] + 1 if abs(e[i]) > MAXE[i] else 0
                    if self.counts[i] > 3:
                        self.tripped = True
        if u is not None:
            self.seen_u = True
            u = u[:2]
            if len(u) != 2 or not all(math.isfinite(x) for x in u):
                self.tripped = True
            else:
                for i in range(2):
                    if abs(u[i]) >= SAT[i]:
                        if self.since[i] is None:
                            self.since[i] = t
                        if t - self.since[i] >= TSAT - 1e-9:
                            self.tripped = True
                    else:
                        self.since[i] = None
        if not self.tripped:   # stale: silent for more than 10 of its periods
            self.tripped = self.stale(t, 10)
        ready = "jointErrors" in self.period and "controlEffort" in self.period \
            and self.armed == set(self.extras)
        return ready and not self.tripped, self.tripped


def weighted(common, rare, percent=1):
    """Mostly ``common`` values, ``percent`` % of the time a ``rare`` one (so that streams
    do not all trip on the first NaN)."""
    return st.tuples(st.integers(0, 99), st.sampled_from(common), st.sampled_from(rare)).map(
        lambda t: t[2] if t[0] < percent else t[1])


err_value = weighted([0.0, 0.5, 0.79, 0.8, 0.81, 1.0, 1.01, -1.5], [math.nan, math.inf])
eff_value = weighted([0.0, 999.0, 1000.0, -1000.0, 1999.0, 2000.0, -2500.0], [math.nan, -math.inf])


def vector(v):
    return st.tuples(st.integers(0, 99), st.lists(v, min_size=2, max_size=2),
                     st.lists(v, min_size=1, max_size=3)).map(lambda t: t[2] if t[0] == 0 else t[1])


# a sample, repeated 1..7 ticks in a row: runs of errors and of saturation are common
segment = st.tuples(
    st.one_of(st.none(), vector(err_value), vector(err_value)),
    st.one_of(st.none(), vector(eff_value), vector(eff_value)),
    weighted([None, True], [False], percent=4),
    st.integers(0, 12),   # 0: restart before this segment
    st.integers(1, 7),
)


@settings(max_examples=examples(80), deadline=None)
@given(st.lists(segment, min_size=1, max_size=25),
       st.lists(st.sampled_from([[0.5, 0.5], [1.5, 0.0], [0.0, 0.9]]), max_size=4))
def test_random_streams_trip_exactly_when_the_rules_say(segments, prefix):
    h = make(extras=("extra",), warm=False)
    model = Model(["extra"])
    # a few clean-ish joint-error samples first, so runs of errors straddle the stream start
    stream = [(e, [0.0, 0.0], True, 1) for e in prefix]
    for e, u, extra, restart, repeat in segments:
        stream.append((e, u, extra, restart))
        stream.extend([(e, u, extra, 1)] * (repeat - 1))
    for e, u, extra, restart in stream:
        if restart == 0:
            h.comp.stop()
            assert h.comp.start()
            model.start()
        t = h.engine.now()
        if e is not None:
            h.feed("jointErrors", np.array(e, dtype=float))
        if u is not None:
            h.feed("controlEffort", np.array(u, dtype=float))
        if extra is not None:
            h.feed("extra", Bool(data=extra))
        was_tripped = model.tripped
        h.step()
        expect = model.step(t, e, u, {"extra": extra})
        assert (h.output("enable"), h.output("error")) == expect
        if was_tripped:
            assert h.output("enable") is False     # once tripped, disabled until a start
        if h.comp.trip_reason:
            event(h.comp.trip_reason.split(" ")[0] + " " + h.comp.trip_reason.split(" ")[1])


# -- stale inputs ---------------------------------------------------------------------------
def test_an_event_driven_safety_wakes_itself_and_trips_when_its_inputs_stop():
    """The run-away of issue 14: a component upstream stops writing, so the event-driven
    Safety is never triggered again. It wakes itself and trips 10 periods later."""
    h = make(period=0.0)
    for _ in range(20):
        assert tick(h, OK_E, OK_U) == (True, False)
    t_stop = h.engine.now()
    for k in range(1, 20):
        h.step()
        if h.output("enable") is False:
            break
    assert h.output("error") is True and k == 11      # silent for 11 ms > 10 periods of 1 ms
    assert h.comp.trip_reason.startswith("no new jointErrors for 0.011 s (its period is 0.001 s")
    assert h.engine.now() - t_stop <= 0.0125


@pytest.mark.parametrize("lost", [1, 3, 4, 10])
def test_a_few_lost_frames_do_not_trip(lost):
    h = make(period=0.0)
    for _ in range(10):
        assert tick(h, OK_E, OK_U) == (True, False)
    h.step(lost)                                        # the bus skipped every slave's update
    assert tick(h, OK_E, OK_U) == (True, False)


def test_an_input_that_delivered_once_has_no_period_and_is_not_stale():
    # e.g. a flag written once after an initialisation
    h = make(extras=("init",), period=0.001)
    tick(h, OK_E, OK_U, init=True)
    for _ in range(50):
        assert tick(h, OK_E, OK_U) == (True, False)


def test_a_restart_forgets_the_periods_and_does_not_count_what_waited_since_before_it():
    """A sample written before the start waits in its connection: its arrival time says
    nothing of the input's period, so a slow input is not taken for a fast one."""
    h = make(period=0.0)
    h.comp.stop()
    h.feed("jointErrors", np.array(OK_E))              # written while stopped
    h.step(30)
    assert h.comp.start()
    for k in range(200):                                # then jointErrors comes at 50 Hz
        e = OK_E if k % 20 == 0 else None
        assert tick(h, e, OK_U)[1] is False, k          # never stale, never tripped


@pytest.mark.parametrize("every", [1, 2, 20])
def test_inputs_at_other_rates_are_stale_only_after_ten_of_their_own_periods(every):
    h = make(extras=("slow",), period=0.0005, tick=0.0005, warm=False)   # a 0.5 ms base tick
    last = None
    for k in range(100):
        if k % every == 0:
            last = h.engine.now()
        tick(h, OK_E, OK_U, **({"slow": True} if k % every == 0 else {}))
    assert not h.comp.tripped
    for _ in range(10 * every * 2):                    # the slow check stops; the loop goes on
        t = h.engine.now()
        tick(h, OK_E, OK_U)
        if h.comp.tripped:
            break
    assert h.comp.trip_reason.startswith("no new slow for")
    period = every * 0.0005
    assert 10 * period < t - last <= 10 * period + 0.0005 + 1e-9   # the first tick past 10 periods


def test_a_flag_written_only_when_it_changes_is_never_stale():
    h = make(extras=("initialised",))
    tick(h, OK_E, OK_U, initialised=False)
    for _ in range(30):
        tick(h, OK_E, OK_U)
    tick(h, OK_E, OK_U, initialised=True)              # once, and never again
    for _ in range(2000):
        assert tick(h, OK_E, OK_U) == (True, False)


def test_a_safety_put_in_runtime_error_keeps_checking():
    h = make()
    h.comp.error()
    for _ in range(3):
        tick(h, [5.0, 0.0], OK_U)
    assert tick(h, [5.0, 0.0], OK_U) == (False, True)


def test_several_samples_in_one_tick_do_not_confuse_the_period():
    h = make(warm=False)
    for _ in range(10):
        h.feed("jointErrors", np.array(OK_E))
        h.feed("jointErrors", np.array(OK_E))         # a DATA connection keeps the last
        tick(h, None, OK_U)
    assert h.output("enable") is True
