"""The engine: data-flow order, same-tick event chains, several rates, loops, clocks."""
import numpy as np
import pytest

from deployer.core import Activity, ConnPolicy, Engine, ScheduleError, connect
from deployer.core.clock import RealtimeClock
from runtime_parts import Counter, Delay, Scale


def chain(engine, n=3, period=0.001, reverse=False):
    src = engine.add(Counter("src"))
    engine.set_activity(src, Activity(period))
    stages = [Scale(f"s{i}") for i in range(n)]
    for s in (reversed(stages) if reverse else stages):
        engine.add(s)
    prev = src.out
    for s in stages:
        connect(prev, s.inp)
        prev = s.out
    for c in [src, *stages]:
        c.configure(); c.start()
    return src, stages


@pytest.mark.parametrize("reverse", [False, True])
def test_event_chain_completes_in_the_same_tick(reverse):
    e = Engine()
    src, stages = chain(e, reverse=reverse)
    e.run(0.005)
    assert stages[-1].out.last[1] == pytest.approx(8 * 0.004)
    assert stages[-1].ran_at == pytest.approx([0.0, 0.001, 0.002, 0.003, 0.004])
    assert e.order()[0] == "src"


def test_several_periods_on_one_schedule():
    e = Engine()
    comps = {}
    for name, period in [("fast", 0.001), ("mid", 0.01), ("slow", 0.04), ("sec", 1.0)]:
        comps[name] = e.add(Counter(name))
        e.set_activity(comps[name], Activity(period))
        comps[name].configure(); comps[name].start()
    e.run(2.0)
    assert [comps[n].n for n in ("fast", "mid", "slow", "sec")] == [2000, 200, 50, 2]
    assert e.clock.dt == pytest.approx(0.001)


def test_half_period_sources_set_the_base_tick():
    e = Engine()
    a, b = e.add(Counter("a")), e.add(Counter("b"))
    e.set_activity(a, Activity(0.001)); e.set_activity(b, Activity(0.0005))
    for c in (a, b):
        c.configure(); c.start()
    e.run(0.01)
    assert (a.n, b.n) == (10, 20)


def test_algebraic_loop_is_named():
    e = Engine()
    x, y = e.add(Scale("x")), e.add(Scale("y"))
    connect(x.out, y.inp)
    connect(y.out, x.inp)
    with pytest.raises(ScheduleError, match=r"algebraic loop: (x -> y -> x|y -> x -> y)"):
        e.order()


def test_buffer_or_non_feedthrough_breaks_a_loop():
    e = Engine()
    x, y = e.add(Scale("x")), e.add(Scale("y"))
    connect(x.out, y.inp)
    connect(y.out, x.inp, ConnPolicy(type=ConnPolicy.BUFFER, size=1))
    assert e.order() == ["x", "y"]
    e2 = Engine()
    x, d = e2.add(Scale("x")), e2.add(Delay("d"))
    connect(x.out, d.inp); connect(d.out, x.inp)
    assert e2.order() == ["d", "x"]


def test_feedback_through_delay_runs_deterministically():
    def run():
        e = Engine()
        src, (s,) = chain(e, n=1)
        d = e.add(Delay("d"))
        e.set_activity(d, Activity(0.001))
        d.configure(); d.start()
        connect(s.out, d.inp)
        e.run(0.01)
        return d.state_.copy()
    assert np.array_equal(run(), run())


def test_stopped_component_does_not_run():
    e = Engine()
    src, stages = chain(e)
    stages[1].stop()
    e.run(0.003)
    assert len(stages[0].ran_at) == 3 and stages[1].ran_at == [] and stages[2].ran_at == []


def test_exception_leaves_the_rest_running():
    e = Engine()
    src, stages = chain(e)
    stages[1].update_hook = lambda: 1 / 0
    e.run(0.003)
    assert stages[1].state.name == "Exception"
    assert src.n == 3 and len(stages[0].ran_at) == 3
    assert "ZeroDivisionError" in e.exceptions[0][2]


def test_scheduled_statement_and_finish_request():
    e = Engine()
    src, _ = chain(e)
    e.at(0.0025, lambda: e.request_finish("operator", "enough"))
    reason = e.run(10.0)
    assert reason == "operator finished: enough"
    assert e.now() == pytest.approx(0.004)  # the tick at 0.003 completes


def test_slave_runs_after_master():
    e = Engine()
    m, s = e.add(Counter("m")), e.add(Counter("s"))
    e.set_activity(m, Activity(0.01)); e.set_activity(s, Activity(slave=True, master="m"))
    for c in (m, s):
        c.configure(); c.start()
    e.run(0.05)
    assert m.n == s.n == 5


def test_simulated_time_is_exact():
    e = Engine()
    src, _ = chain(e)
    e.run(100.0)
    assert e.clock.tick == 100_000 and e.now() == 100.0


def test_realtime_clock_paces_and_reports():
    e = Engine(realtime=True)
    assert isinstance(e.clock, RealtimeClock)
    src, _ = chain(e, period=0.002)
    import time
    t0 = time.perf_counter()
    e.run(0.05)
    assert time.perf_counter() - t0 >= 0.045
    stats = e.clock.stats()
    assert stats["ticks"] == 25 and set(stats) >= {"misses", "jitter_mean", "jitter_p99", "jitter_max"}
    assert "deadline misses" in e.clock.report()


def test_feedback_into_a_polled_port_is_read_one_tick_late():
    e = Engine()
    src, (x,) = chain(e, n=1)
    y = e.add(Scale("y")); y.configure(); y.start()
    connect(x.out, y.inp)
    connect(y.out, x.aux)  # like Safety.enable -> Controller.enable on the real robot
    assert e.order() == ["src", "s0", "y"]
    e.run(0.003)
    fs, v = x.aux.read()
    assert v[1] == pytest.approx(4 * 0.002)  # y's output of the last tick, not a loop
