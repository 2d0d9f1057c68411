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

from deployer.core import Activity, Engine, Input, NewData, NoData, Output, State, TaskContext, connect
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


def same(a, b):
    """Equal structures, discrete values exactly, floats to 1e-12 relative: the two modes
    may round differently (a fused multiply-add), never by more."""
    if isinstance(a, float) or isinstance(b, float):
        return isinstance(a, (int, float)) and isinstance(b, (int, float)) and \
            bool(np.isclose(a, b, rtol=1e-12, atol=1e-15)) and type(a) is type(b)
    if isinstance(a, (list, tuple)):
        return isinstance(b, (list, tuple)) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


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
        e.run(0.1)
        assert e.jit_refusal == "", e.jit_refusal
        stats = e.kernels._plan.kernel.stats
        print(stats.cache_hits and "hit" or "miss")
    """))
    env = dict(os.environ, DEPLOYER_CACHE=str(tmp_path / "cache"))
    env.pop(NO_JIT_ENV, None)
    runs = [subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=env,
                           timeout=300) for _ in range(2)]
    assert [r.returncode for r in runs] == [0, 0], runs[0].stderr + runs[1].stderr
    assert [r.stdout.split()[-1] for r in runs] == ["miss", "hit"]
    assert list((tmp_path / "cache").glob("graph_*.py"))


def test_a_step_compiled_alone_follows_an_edited_helper_in_another_module(tmp_path):
    """numba's own cache checks only the step's file: a helper in another module, edited,
    must not leave the old machine code in use (kernel.compiled_step)."""
    (tmp_path / "helper.py").write_text(textwrap.dedent("""
        from numba.extending import register_jitable
        @register_jitable
        def gain(x):
            return 2.0 * x
    """))
    (tmp_path / "stepmod.py").write_text(textwrap.dedent("""
        import helper
        def step(x):
            return helper.gain(x)
    """))
    script = tmp_path / "run.py"
    script.write_text(textwrap.dedent(f"""
        import sys
        sys.path[:0] = [{str(tmp_path)!r}, {str(Path(__file__).parents[3])!r}]
        import stepmod
        from deployer.core.kernel import compiled_step
        fn = compiled_step(stepmod.step)
        print(fn(1.5), fn.stats.cache_hits and "hit" or "miss")
    """))
    env = dict(os.environ, DEPLOYER_CACHE=str(tmp_path / "cache"))
    env.pop("NUMBA_CACHE_DIR", None)

    def run(**extra: str) -> list[str]:
        r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                           env=dict(env, **extra), timeout=300)
        assert r.returncode == 0, r.stderr
        return r.stdout.split()

    helper = tmp_path / "helper.py"
    version_a = helper.read_text()
    assert run() == ["3.0", "miss"]
    assert run() == ["3.0", "hit"]
    helper.write_text(version_a.replace("2.0 * x", "3.0 * x"))
    assert run(NUMBA_CACHE_DIR=str(tmp_path / "elsewhere")) == ["4.5", "miss"]
    assert run() == ["4.5", "miss"]             # the first cache holds only version A
    assert run() == ["4.5", "hit"]
    helper.write_text(version_a)
    assert run() == ["3.0", "hit"]              # each version is an entry of its own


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
        e.run(0.1)
        outcomes.append((c.state, [(t, n) for t, n, _ in e.exceptions]))
        if jit:    # remembered for the plan, whatever the component's state says later
            assert "the compiled schedule failed" in e.kernels._shape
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
        assert e.jit_refusal == "" or not jit
        got.append((halve.runs, count.n, count.count.last, type(count.count.last), halve.flag.last,
                    list(halve.y.last)))
    assert same(got[0], got[1])
    assert got[1][0] == 50.0 and got[1][3] is int and got[1][4] is True
    assert 0 < got[1][1] < 50       # the flag turned true part of the way through


# -- the rules a step may rely on, the same in both modes ------------------------------------
class Scratch(KernelComponent):
    """Writes its output only now and then and uses its input as scratch: the step is
    handed fresh zeros for its outputs and a fresh copy of its input every time."""
    u = Input("doubles", size=4)
    y = Output("doubles", size=2)
    kernel = Kernel(state=("n",))
    n = 0.0

    @staticmethod
    def step_kernel(p, x, flow, u, y):
        x[0] += 1.0
        if x[0] % 3.0 == 0.0:
            y[0] = u[0]
        y[1] += 1.0                 # an output used as memory: 1 every time
        u[0] *= 2.0                 # scratch: the next tick sees the sample again
        return 0


class Poly(KernelComponent):
    """The sum of a list property, which a statement resizes between chunks."""
    y = Output("double")
    kernel = Kernel(params=("coeffs",))

    def __init__(self, name):
        super().__init__(name)
        self.coeffs = [1.0, 2.0]

    @staticmethod
    def step_kernel(p, x, flow, y):
        s = 0.0
        for i in range(p.size):
            s += p[i]
        y[0] = s
        return 0


class Timer(KernelComponent):
    """No ports, only state (last in the schedule)."""
    kernel = Kernel(state=("t",))
    t = 0.0

    @staticmethod
    def step_kernel(p, x, flow):
        x[0] += 1.0
        return 0


def test_fresh_outputs_fresh_inputs_resized_properties_and_a_portless_block():
    got = []
    for jit in (False, True):
        e = Engine(jit=jit)
        src, scratch, poly, timer = (e.add(Source("src")), e.add(Scratch("scratch")), e.add(Poly("poly")),
                                     e.add(Timer("timer")))
        for c, period in ((src, 0.004), (scratch, 0.001), (poly, 0.001), (timer, 0.001)):
            e.set_activity(c, Activity(period))      # scratch reads OldData 3 ticks in 4
        connect(src.out, scratch.u)
        for c in (src, scratch, poly, timer):
            assert c.configure() and c.start()
        e.at(0.05, lambda p=poly: setattr(p, "coeffs", [1.0, 2.0, 3.0]))
        e.run(0.1)
        assert e.jit_refusal == "" or not jit
        got.append((list(scratch.y.last), list(scratch.u.last), poly.y.last, timer.t, e.clock.tick))
    assert same(got[0], got[1])
    assert got[1][1] == [1.0 + 0.5 * 24, 2.0 + 0.5 * 24, 3.0 + 0.5 * 24]   # the writer's width
    assert got[1][0][1] == 1.0 and got[1][2] == 6.0 and got[1][3] == 100.0


class Trip(KernelComponent):
    """Enables its reader; at its 5th tick its status says trip, and on_status disables."""
    enable = Output("double")
    kernel = Kernel(state=("n",))
    n = 0.0

    @staticmethod
    def step_kernel(p, x, flow, enable):
        x[0] += 1.0
        enable[0] = 1.0
        return 1 if x[0] == 5.0 else 0

    def on_status(self, code):
        self.enable.write(0.0)


class Seen(KernelComponent):
    """Counts the ticks its enable input read 0."""
    enable = Input("double")
    kernel = Kernel(state=("off",))
    off = 0.0

    @staticmethod
    def step_kernel(p, x, flow, enable):
        if flow[0] != 0 and enable[0] == 0.0:
            x[0] += 1.0
        return 0


def test_on_status_acts_within_its_tick_for_the_components_after_it():
    got = []
    for jit in (False, True):
        e = Engine(jit=jit)
        trip, seen = e.add(Trip("trip")), e.add(Seen("seen"))
        for c in (trip, seen):
            e.set_activity(c, Activity(0.001))
        connect(trip.enable, seen.enable)
        for c in (trip, seen):
            assert c.configure() and c.start()
        e.run(0.1)
        got.append((seen.off, trip.n, e.clock.tick))
    assert got[0] == got[1] == (1.0, 100.0, 100)


class Hooked(KernelComponent):
    """A step, and an update hook of its own: it must run interpreted."""
    y = Output("double")
    kernel = Kernel(state=("n",))
    n = 0.0
    hooked = 0

    @staticmethod
    def step_kernel(p, x, flow, y):
        x[0] += 1.0
        y[0] = x[0]
        return 0

    def update_hook(self):
        self.hooked += 1
        super().update_hook()


def test_a_component_with_its_own_update_hook_runs_interpreted():
    e = Engine(jit=True)
    c = e.add(Hooked("c"))
    e.set_activity(c, Activity(0.001))
    assert c.configure() and c.start()
    e.run(0.1)
    assert c.hooked == 100 and "update of its own" in e.jit_refusal


def test_a_kernel_component_may_not_define_step():
    with pytest.raises(TypeError, match="step_kernel"):
        class Wrong(KernelComponent):
            @staticmethod
            def step(p, x, flow):
                return 0


def _random_step(n_in, n_out):
    """A step of n_in inputs and n_out outputs mixing its parameter, inputs and flows."""
    names = [f"i{m}" for m in range(n_in)] + [f"o{j}" for j in range(n_out)]
    body = [f"def step(p, x, flow, {', '.join(names)}):", "    x[2] += 1.0"]
    for m in range(n_in):
        body += [f"    x[1] += flow[{m}] * (x[2] + {m + 1})",
                 f"    for e in range(i{m}.size):", f"        x[0] += p[0] * i{m}[e] * (e + 1)"]
    for j in range(n_out):
        body += [f"    for e in range(o{j}.size):", f"        o{j}[e] = x[0] * 0.1 + e + {j} + 0.001 * x[2]"]
    body.append("    return 0")
    space: dict = {}
    exec("\n".join(body), space)   # noqa: S102 - test code of our own
    return space["step"]


def _random_graph(seed, jit):
    import random
    r = random.Random(seed)
    e = Engine(jit=jit)
    comps = []
    for i in range(r.randint(2, 5)):
        n_in, n_out = r.randint(0, 2), r.randint(1, 2)
        ns = {f"i{m}": Input("doubles", size=r.randint(1, 3)) for m in range(n_in)}
        ns.update({f"o{j}": Output("doubles", size=r.randint(1, 3)) for j in range(n_out)})
        ns.update(kernel=Kernel(params=("g",), state=("acc",)), feedthrough=r.random() < 0.7,
                  step_kernel=staticmethod(_random_step(n_in, n_out)), g=0.5)
        cls = type(f"R{seed}_{i}", (KernelComponent,), ns)
        c = e.add(cls(f"c{i}"))
        c.acc = [0.0, 0.0, 0.0]
        e.set_activity(c, Activity(r.choice([0.001, 0.002, 0.003, 0.005])))
        comps.append(c)
    for c in comps:
        for port in c.kernel_inputs():
            if r.random() < 0.8:
                connect(r.choice(r.choice(comps).kernel_outputs()), port)
    for c in comps:
        assert c.configure() and c.start()
    for _ in range(r.randint(0, 4)):
        c, v = r.choice(comps), r.uniform(-1, 1)
        e.at(r.uniform(0, 0.2), lambda c=c, v=v: setattr(c, "g", v))
    return e, comps, [r.uniform(0.0, 0.12) for _ in range(r.randint(1, 4))]


@pytest.mark.parametrize("seed", range(4))
def test_random_graphs_agree_in_both_modes(seed, caplog):
    # random strides, widths, feedback (a reader before its writer), statements, pieces
    results = []
    for jit in (False, True):
        e, comps, pieces = _random_graph(seed, jit)
        for d in pieces:
            e.run(d)
        snap = [e.clock.tick]
        for c in comps:
            snap.append((c.name, c.state, list(c.acc)))
            snap += [(p.full_name, None if p.last is None else np.atleast_1d(p.last).tolist(),
                      [ch.new for ch in p.channels]) for p in c.kernel_outputs() + c.kernel_inputs()]
        results.append(snap)
    assert same(results[0], results[1])


def test_library_components_compile_with_the_graph():
    # MATH::Gain and SOURCES::ConstantSignal are written as steps: chains of them run as
    # one kernel, and a sample of the wrong size follows the library's rule, with its
    # report, in both modes
    from blocks.math.gain import Gain
    from blocks.sources.constant_signal import ConstantSignal
    got = []
    for jit in (False, True):
        e = Engine(jit=jit)
        src, g1, g2 = e.add(Source("src")), e.add(Gain("g1")), e.add(Gain("g2"))
        const, g3 = e.add(ConstantSignal("const")), e.add(Gain("g3"))
        e.set_activity(src, Activity(0.002))
        e.set_activity(const, Activity(0.005))
        const.vector_size, const.value = 2, np.array([0.25, -3.0])
        for g, k in ((g1, [2.0, -1.0]), (g2, [0.5, 4.0]), (g3, [3.0, 1.0 / 3.0])):
            g.vectorsize = 2
            g.gain = np.array(k)
        connect(src.out, g1.in_)        # 3 values into 2: the extra one is ignored
        connect(g1.out, g2.in_)
        connect(const.out, g3.in_)
        for c in (src, g1, g2, const, g3):
            assert c.configure() and c.start()
        e.at(0.05, lambda c=const: c.property("value").set([1.0, 2.0]))
        e.run(0.1)
        assert e.jit_refusal == "" or not jit
        got.append((g2.out.last.tolist(), g1.out.last.tolist(), sorted(g1._reported),
                    g3.out.last.tolist()))
    assert same(got[0], got[1])
    assert got[1][1] == [2.0 * (1.0 + 0.5 * 49), -(2.0 + 0.5 * 49)] and got[1][2] == ["in:size"]
    assert same(got[1][3], [3.0, 2.0 / 3.0])


def test_a_wake_up_and_a_trigger_asked_between_chunks_run_as_interpreted():
    got = []
    for jit in (False, True):
        e = Engine(jit=jit)
        slow, src = e.add(Timer("slow")), e.add(Source("src"))
        e.set_activity(slow, Activity(0.01))
        e.set_activity(src, Activity(0.001))
        for c in (slow, src):
            assert c.configure() and c.start()
        e.at(0.0415, lambda s=slow: s.wake_after(0.003))       # an operation's wake-up
        e.at(0.0715, lambda s=slow: s._trigger_op())           # the trigger operation
        e.run(0.2)
        got.append((slow.t, slow._wake_tick, src.ticks))
    assert got[0] == got[1] and got[1][0] == 22.0


def test_the_cache_key_follows_the_globals_a_step_reads():
    from deployer.core.kernel_cache import key_of

    def step_reading(gain):
        space = {"GAIN": gain}
        exec("def step(p, x, flow, y):\n    y[0] = GAIN\n    return 0\n", space)  # noqa: S102
        return space["step"]

    assert key_of("source", [step_reading(2.0)]) != key_of("source", [step_reading(3.0)])
    assert key_of("source", [step_reading(2.0)]) == key_of("source", [step_reading(2.0)])


# -- a schedule split around Python components --------------------------------------------
class PyBlock(TaskContext):
    """A Python component between compiled ones: out = acc, acc += g * sum(in); with
    ``reach``, every 7th run it changes a compiled peer's parameter and every 23rd stops
    and starts it (as a supervisor does)."""
    inp = Input("doubles", name="in")
    ev = Input("doubles", event=True)
    out = Output("doubles", size=2)
    g = 0.25
    reaches_peers = False

    def __init__(self, name, peer=None):
        super().__init__(name)
        self.peer, self.acc, self.runs = peer, 0.0, 0

    def update_hook(self):
        self.runs += 1
        for port in (self.inp, self.ev):
            status, v = port.read()
            if status != NoData:
                self.acc += self.g * float(np.sum(v)) + (1.0 if status == NewData else 0.0)
        self.out.write([self.acc, float(self.runs)])
        if self.peer is not None:
            if self.runs % 7 == 0 and type(self).reaches_peers is True:
                self.peer.g = -self.peer.g
            if self.runs % 23 == 0:
                self.peer.stop()
            if self.runs % 23 == 5:
                self.peer.start()


class Reaching(PyBlock):
    reaches_peers = True


class Starting(PyBlock):
    """Reaches its peer by its lifecycle only (as the Supervisor does)."""
    reaches_peers = "lifecycle"


def _mixed_graph(seed, jit):
    import random
    e, comps, pieces = _random_graph(seed, jit)
    r = random.Random(seed + 100)
    kernels = list(comps)
    for c in kernels:
        c.stop()
    pys = []
    for n in range(r.randint(1, 3)):
        cls = (Reaching, Starting, PyBlock)[n]
        py = e.add(cls(f"py{n}", peer=r.choice(kernels) if n < 2 else None))
        e.set_activity(py, Activity(r.choice([0.001, 0.002, 0.0])))
        pys.append(py)
    for py in pys:      # fed by compiled components, and feeding them (ports left open get none)
        connect(r.choice(r.choice(kernels).kernel_outputs()), py.inp)
        connect(r.choice(r.choice(kernels).kernel_outputs()), py.ev)
        free = [p for c in kernels for p in c.kernel_inputs() if not p.channels]
        if free:
            connect(py.out, r.choice(free))
    for c in kernels + pys:
        assert c.configure() and c.start()
    return e, kernels + pys, pieces


def _mixed_snapshot(e, comps):
    snap = [e.clock.tick]
    for c in comps:
        snap.append((c.name, c.state, list(getattr(c, "acc", [0.0])) if isinstance(c, KernelComponent)
                     else [c.acc, c.runs], getattr(c, "g", None)))
        ports = c.kernel_outputs() + c.kernel_inputs() if isinstance(c, KernelComponent) else \
            [c.out, c.inp, c.ev]
        snap += [(p.full_name, None if p.last is None else np.atleast_1d(p.last).tolist(),
                  [ch.new for ch in p.channels]) for p in ports]
    return snap


@pytest.mark.parametrize("seed", range(6))
def test_a_schedule_split_around_python_components_agrees_in_both_modes(seed):
    results = []
    for jit in (False, True):
        e, comps, pieces = _mixed_graph(seed, jit)
        for d in pieces + [0.3]:
            e.run(d)
        results.append(_mixed_snapshot(e, comps))
        if jit:
            assert "run as kernels" in e.jit_refusal, e.jit_refusal
    assert same(results[0], results[1])


def test_a_status_code_in_a_split_schedule_is_handled_in_its_tick():
    (e0, c0, a), (e1, c1, b) = run_both(0.5, trip=0.05, python_part=True)
    assert e0.exceptions == e1.exceptions and len(e1.exceptions) == 1
    assert c1[1].state is State.Exception
    assert_same(a, b)
    assert c0[4].ran_at == c1[4].ran_at


class Widening(TaskContext):
    """A Python writer whose sample grows from 2 to 4 values at ``width``'s write."""
    out = Output("doubles")
    width = 2
    reaches_peers = False

    def update_hook(self):
        self.out.write([self.time()] * self.width)


@pytest.mark.parametrize("cls", [Overrun, Integrate])
def test_a_failing_step_or_a_resized_sample_in_a_split_schedule(cls, caplog):
    # beside a Python component: an IndexError puts the component in Exception at the same
    # tick in both modes; a Python sample that changes size mid-run is conformed in both
    outcomes = []
    for jit in (False, True):
        e = Engine(jit=jit)
        w, c = e.add(Widening("w")), e.add(cls("c"))
        for comp in (w, c):
            e.set_activity(comp, Activity(0.001))
        if cls is Integrate:
            connect(w.out, c.u)
            e.at(0.0405, lambda w=w: setattr(w, "width", 4))
        assert w.configure() and c.configure() and w.start() and c.start()
        e.run(0.1)
        state = list(c.xi) if cls is Integrate else None
        outcomes.append((c.state, [(t, n) for t, n, _ in e.exceptions], state,
                         None if c.kernel_outputs()[0].last is None else list(c.kernel_outputs()[0].last)))
        if jit:
            assert "run as kernels" in e.jit_refusal or cls is Overrun
    assert same(outcomes[0], outcomes[1])
    assert (outcomes[1][0] is State.Exception) == (cls is Overrun)


def test_a_python_component_reaches_others_when_it_has_peers_or_says_so():
    from deployer.core.segments import reaches
    a, b = Scale("a"), Scale("b")
    assert not reaches(a)
    a.peers["b"] = b            # addPeer: the RTT way to another component's operations
    assert reaches(a)
    assert reaches(Reaching("r")) and not reaches(PyBlock("p"))
    from blocks.supervisory.supervisor import Supervisor
    assert reaches(Supervisor("s")) == "lifecycle"   # it starts and stops what it finds


def test_a_tap_that_fails_fails_its_writer_in_both_modes():
    outcomes = []
    for jit in (False, True):
        e, comps = deploy(jit)

        class Tap:
            n = 0

            def push(self, sample):
                Tap.n += 1
                if Tap.n == 30:
                    raise OSError("disk full")

        comps[1].y.sinks.append(Tap())
        e.run(0.1)
        outcomes.append(([(t, n, m) for t, n, m in e.exceptions], snapshot(comps)))
    assert outcomes[0][0] == outcomes[1][0] and "disk full" in outcomes[1][0][0][2]
    assert_same(outcomes[0][1], outcomes[1][1])


class Acc(KernelComponent):
    """x += g (1 + u), y = x."""
    u = Input("doubles", size=1)
    y = Output("doubles", size=1)
    kernel = Kernel(params=("g",), state=("x",))
    g = 1.0

    def __init__(self, name):
        super().__init__(name)
        self.x = [0.0]

    @staticmethod
    def step_kernel(p, x, flow, u, y):
        x[0] += p[0] * (1.0 + u[0])
        y[0] = x[0]
        return 0


class Stopper(TaskContext):
    """Stops a compiled component at its 20th run and starts it at its 25th, holding it
    by an attribute only (no peers, nothing declared)."""
    out = Output("doubles", size=1)

    def __init__(self, name, other):
        super().__init__(name)
        self.other, self.n = other, 0

    def update_hook(self):
        self.n += 1
        self.out.write([float(self.n)])
        if self.n == 20:
            self.other.stop()
        if self.n == 25:
            self.other.start()


def test_a_lifecycle_call_from_any_python_component_writes_the_kernels_back():
    # found by a review: the kernels' state was lost for the rest of the chunk
    got = []
    for jit in (False, True):
        e = Engine(jit=jit)
        a, b = e.add(Acc("a")), e.add(Acc("b"))
        py, c = e.add(Stopper("py", b)), e.add(Acc("c"))
        connect(a.y, b.u)
        connect(py.out, c.u)
        for comp in (a, b, py, c):
            e.set_activity(comp, Activity(0.001))
            assert comp.configure() and comp.start()
        e.run(0.1)
        got.append((a.x, b.x, b.state, c.x))
    assert same(got[0], got[1]) and got[1][0] == [100.0]


def test_a_parameter_changed_in_place_one_level_down_is_seen_in_both_modes():
    # found by a review: the interpreted update kept a list of arrays by identity
    class Nested(Acc):
        kernel = Kernel(params=("w",), state=("x",))

        def __init__(self, name):
            super().__init__(name)
            self.w = [np.array([1.0]), np.array([2.0])]

        @staticmethod
        def step_kernel(p, x, flow, u, y):
            x[0] += p[0] + p[1]
            y[0] = x[0]
            return 0

    got = []
    for jit in (False, True):
        e = Engine(jit=jit)
        k, py = e.add(Nested("k")), e.add(Stopper("py", None))
        py.n = -10 ** 9                  # it never reaches its stop
        for comp in (k, py):
            e.set_activity(comp, Activity(0.001))
            assert comp.configure() and comp.start()
        e.at(0.0505, lambda k=k: k.w[0].__setitem__(0, 100.0))
        e.run(0.1)
        got.append(k.x)
    assert got[0] == got[1] == [51 * 3.0 + 49 * 102.0]


def test_a_recorded_run_is_split_and_records_the_same_rows():
    # a Reporter (a Session's --record) says which ports it reads: they are written every
    # tick, and the schedule runs split instead of interpreted
    from deployer.core.recorder import Reporter, RowBuffer
    got = []
    for jit in (False, True):
        e, comps = deploy(jit, trip=0.05, python_part=True)
        src, integ, filt, lonely, scale = comps
        buffer = RowBuffer()
        reporter = Reporter(buffer, [integ.y, filt.u, filt.y, scale.out])
        e.tick_hooks.append(reporter.sample)
        e.run(0.2)
        reporter.close()
        got.append((buffer.columns, buffer.times, buffer.rows, [t for t, _, _ in e.exceptions],
                    snapshot(comps)))
        if jit:
            assert "recorded by tick" in e.jit_refusal or "run as kernels" in e.jit_refusal, e.jit_refusal
            assert "run as kernels" in e.jit_refusal
    (c0, t0, r0, x0, s0), (c1, t1, r1, x1, s1) = got
    assert c0 == c1 and t0 == t1 and x0 == x1 and len(r0) == 200
    np.testing.assert_allclose(np.array(r0, dtype=float), np.array(r1, dtype=float), rtol=1e-12, atol=1e-15)
    assert_same(s0, s1)


def test_a_hook_that_may_read_anything_keeps_the_run_interpreted():
    e, comps = deploy(True)
    seen = []
    e.tick_hooks.append(lambda t: seen.append(comps[1].xi[0]))
    e.run(0.05)
    assert "reads anything" in e.jit_refusal and len(seen) == 50
