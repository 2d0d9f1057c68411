"""The compiled graph: a schedule of KernelComponents runs as one numba kernel, and agrees
with the interpreted mode tick for tick (values to 1e-12, discrete events exactly)."""
import fractions
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from deployer.core import Activity, Engine, Input, Output, State, connect
from deployer.core.compiled import NO_JIT_ENV, jit_wanted
from deployer.core.kernel import Kernel, KernelComponent
from runtime_parts import Scale

pytest.importorskip("numba")


class Source(KernelComponent):
    """A ramp of 3 entries: out = value + slope * ticks so far."""
    out = Output("doubles", size=3)
    kernel = Kernel(params=("value", "slope"), state=("ticks",))
    value = [1.0, 2.0, 3.0]
    slope = 0.5
    ticks = 0.0

    @staticmethod
    def step_kernel(p, x, flow, out):
        for i in range(out.size):
            out[i] = p[i] + p[3] * x[0]
        x[0] += 1.0
        return 0


class Integrate(KernelComponent):
    """y = xi (4 entries: a wider reader gets zeros past the writer's 3), xi += k * dt * u;
    status 7 once xi[0] passes ``trip``; ``flows`` counts NoData and NewData reads."""
    u = Input("doubles", size=4)
    y = Output("doubles", size=4)
    kernel = Kernel(params=("k", "trip"), state=("xi", "flows"))
    k = 1.0
    trip = 1e9

    def __init__(self, name):
        super().__init__(name)
        self.xi = [0.0] * 4
        self.flows = [0.0, 0.0]

    @staticmethod
    def step_kernel(p, x, flow, u, y):
        if flow[0] == 0:
            x[4] += 1.0
        elif flow[0] == 2:
            x[5] += 1.0
        for i in range(y.size):
            y[i] = x[i]
            x[i] += p[0] * 1e-3 * u[i]
        return 7 if x[0] > p[1] else 0

    def on_status(self, code):
        raise RuntimeError(f"xi passed the trip level (status {code})")


class Filter(KernelComponent):
    """A first-order low-pass of a double, run every other tick (not feedthrough-free)."""
    u = Input("doubles", size=4)
    y = Output("double")
    kernel = Kernel(params=("a",), state=("z",))
    a = 0.9
    z = 0.0

    @staticmethod
    def step_kernel(p, x, flow, u, y):
        x[0] = p[0] * x[0] + (1.0 - p[0]) * (u[0] + u[3])
        y[0] = x[0]
        return 0


class Lonely(KernelComponent):
    """An input nobody feeds: NoData every tick."""
    u = Input("double")
    y = Output("double")
    kernel = Kernel(state=("nodata",))
    nodata = 0.0

    @staticmethod
    def step_kernel(p, x, flow, u, y):
        if flow[0] == 0:
            x[0] += 1.0
        y[0] = x[0]
        return 0


def deploy(jit, trip=1e9, python_part=False):
    e = Engine(jit=jit)
    src, integ, filt, lonely = Source("src"), Integrate("integ"), Filter("filt"), Lonely("lonely")
    integ.trip = trip
    comps = [src, integ, filt, lonely]
    for c in comps:
        e.add(c)
        e.set_activity(c, Activity(0.002 if c is filt else 0.001))
    connect(src.out, integ.u)
    connect(integ.y, filt.u)
    if python_part:
        scale = e.add(Scale("scale"))
        connect(integ.y, scale.inp)
        comps.append(scale)
    for c in comps:
        assert c.configure() and c.start()
    return e, comps


def snapshot(comps):
    src, integ, filt, lonely = comps[:4]
    return {"ticks": src.ticks, "xi": list(integ.xi), "flows": list(integ.flows), "z": filt.z,
            "nodata": lonely.nodata, "y": list(integ.y.last), "filt": filt.y.last,
            "states": [c.state for c in comps]}


def assert_same(a, b):
    assert a["states"] == b["states"] and a["flows"] == b["flows"] and a["ticks"] == b["ticks"]
    assert a["nodata"] == b["nodata"]
    for key in ("xi", "y", "z", "filt"):
        np.testing.assert_allclose(a[key], b[key], rtol=1e-12, atol=1e-15)


def run_both(duration, **kw):
    out = []
    for jit in (False, True):
        e, comps = deploy(jit, **kw)
        e.at(0.1234, lambda e=e: setattr(e.components["integ"], "k", -2.0))  # an --at write
        e.run(duration)
        out.append((e, comps, snapshot(comps)))
    return out


def test_the_compiled_graph_agrees_with_the_interpreted_one_tick_for_tick():
    (e0, _, a), (e1, _, b) = run_both(0.5)
    assert e1.jit_refusal == "" and e0.clock.tick == e1.clock.tick == 500
    assert_same(a, b)
    assert b["flows"] == [0.0, 500.0]          # every tick new data; never NoData
    assert b["nodata"] == 500.0                 # the unfed input: NoData each of its ticks
    assert b["ticks"] == 500.0 and b["y"][3] == 0.0   # the 4th entry: the writer has 3


def test_a_run_in_pieces_is_the_same_in_both_modes():
    runs = []
    for jit in (False, True):
        e, comps = deploy(jit)
        for _ in range(7):
            e.run(0.0713)          # each ends at the first tick at or after its end: 72 ticks
        runs.append((e.clock.tick, snapshot(comps)))
    assert runs[0][0] == runs[1][0] == 7 * 72
    assert_same(runs[0][1], runs[1][1])


def test_a_status_code_is_handled_in_its_tick_by_the_component_s_rule():
    (e0, c0, a), (e1, c1, b) = run_both(0.5, trip=0.05)
    assert e0.exceptions == e1.exceptions
    assert len(e1.exceptions) == 1
    t, name, message = e1.exceptions[0]
    assert name == "integ" and "passed the trip level (status 7)" in message and 0.0 < t < 0.5
    assert c1[1].state is State.Exception
    assert_same(a, b)                           # the rest ran on, interpreted after the trip
    assert "integ is Exception" in e1.jit_refusal


def test_a_component_without_a_step_runs_the_schedule_interpreted():
    (e0, c0, a), (e1, c1, b) = run_both(0.05, python_part=True)
    assert "scale" in e1.jit_refusal and "no compilable step" in e1.jit_refusal
    assert_same(a, b)


def test_no_jit_from_the_environment(monkeypatch):
    monkeypatch.setenv(NO_JIT_ENV, "1")
    assert not jit_wanted() and Engine().jit is False
    monkeypatch.setenv(NO_JIT_ENV, "0")
    assert jit_wanted()


def test_a_second_process_loads_the_kernel_from_the_cache(tmp_path):
    # the same graph in two fresh processes: the second finds the machine code on disk
    script = tmp_path / "graph.py"
    script.write_text(textwrap.dedent(f"""
        import sys
        sys.path[:0] = [{str(Path(__file__).parent)!r}, {str(Path(__file__).parents[2])!r},
                        {str(Path(__file__).parents[3])!r}]
        from test_compiled import deploy
        e, comps = deploy(True)
        e.run(0.01)
        assert e.jit_refusal == "", e.jit_refusal
        stats = e._compiled.kernel.stats
        print(stats.cache_hits and "hit" or "miss")
    """))
    env = dict(os.environ, DEPLOYER_CACHE=str(tmp_path / "cache"))
    env.pop(NO_JIT_ENV, None)
    runs = [subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=env,
                           timeout=300) for _ in range(2)]
    assert [r.returncode for r in runs] == [0, 0], runs[0].stderr + runs[1].stderr
    assert [r.stdout.split()[-1] for r in runs] == ["miss", "hit"]
    assert list((tmp_path / "cache").glob("graph_*.py"))


class Overrun(KernelComponent):
    """Writes one entry past its output: an IndexError, in both modes."""
    y = Output("doubles", size=2)
    kernel = Kernel()

    @staticmethod
    def step_kernel(p, x, flow, y):
        for i in range(y.size + 1):
            y[i] = 1.0
        return 0


class NotCompilable(KernelComponent):
    """A step numba cannot type (a Python object)."""
    y = Output("double")
    kernel = Kernel()

    @staticmethod
    def step_kernel(p, x, flow, y):
        y[0] = float(fractions.Fraction(1, 2))
        return 0


@pytest.mark.parametrize("cls", [Overrun, NotCompilable])
def test_a_step_that_fails_compiled_fails_by_the_interpreted_rule(cls, caplog):
    outcomes = []
    for jit in (False, True):
        e = Engine(jit=jit)
        c = e.add(cls("c"))
        e.set_activity(c, Activity(0.001))
        assert c.configure() and c.start()
        e.run(0.01)
        outcomes.append((c.state, [(t, n) for t, n, _ in e.exceptions]))
        if jit:
            assert "the compiled schedule failed" in e.jit_refusal
    assert outcomes[0] == outcomes[1]
    assert (outcomes[1][0] is State.Exception) == (cls is Overrun)    # the other one runs on


def test_a_port_tapped_mid_run_records_every_tick_in_both_modes():
    got = []
    for jit in (False, True):
        e, comps = deploy(jit)
        samples = []

        class Tap:
            def push(self, sample):
                samples.append(float(np.atleast_1d(sample)[0]))

        e.run(0.05)
        comps[1].y.sinks.append(Tap())
        e.run(0.05)
        got.append(samples)
    assert len(got[0]) == len(got[1]) == 50
    np.testing.assert_allclose(got[0], got[1], rtol=1e-12)


class Halve(KernelComponent):
    """Event-driven: y = u / 2 on each new u; flag = y[0] > 1 (a bool port)."""
    u = Input("doubles", size=3, event=True)
    y = Output("doubles", size=3)
    flag = Output("bool")
    kernel = Kernel(state=("runs",))
    runs = 0.0

    @staticmethod
    def step_kernel(p, x, flow, u, y, flag):
        x[0] += 1.0
        for i in range(y.size):
            y[i] = 0.5 * u[i]
        flag[0] = 1.0 if y[0] > 1.0 else 0.0
        return 0


class CountTrue(KernelComponent):
    """Periodic: counts the new samples that are true, and outputs the count (an int port)."""
    flag = Input("bool")
    count = Output("int")
    kernel = Kernel(state=("n",))
    n = 0.0

    @staticmethod
    def step_kernel(p, x, flow, flag, count):
        if flow[0] == 2 and flag[0] != 0.0:
            x[0] += 1.0
        count[0] = x[0]
        return 0


def test_event_ports_and_bool_and_int_ports_in_both_modes():
    got = []
    for jit in (False, True):
        e = Engine(jit=jit)
        src, halve, count = e.add(Source("src")), e.add(Halve("halve")), e.add(CountTrue("count"))
        e.set_activity(src, Activity(0.002))          # halve runs on its data: every other tick
        e.set_activity(count, Activity(0.001))
        connect(src.out, halve.u)
        connect(halve.flag, count.flag)
        for c in (src, halve, count):
            assert c.configure() and c.start()
        e.run(0.1)
        assert e.jit_refusal == ""
        got.append((halve.runs, count.n, count.count.last, type(count.count.last), halve.flag.last,
                    list(halve.y.last)))
    assert got[0] == got[1]
    assert got[1][0] == 50.0 and got[1][3] is int and got[1][4] is True
    assert 0 < got[1][1] < 50       # the flag turned true part of the way through
