"""Hooks specialised to their connections behave exactly as the hooks as written."""
import traceback

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from budget import examples

from deployer.core import (Activity, ConnPolicy, Engine, Input, NewData, NoData, OldData, Output, TaskContext,
                           connect)
from deployer.core.specialise import specialise

SCALE = 3.0  # a module global read by a hook


class Source(TaskContext):
    out = Output("double")

    def __init__(self, name):
        super().__init__(name)
        self.n = 0

    def update_hook(self):
        self.n += 1
        self.out.write(float(self.n))


class Mix(TaskContext):
    """Reads a polled, an event and an unconnected port; writes two outputs; fails on 13."""
    a = Input("double")
    b = Input("double", event=True)
    spare = Input("double")
    out = Output("double")
    twice = Output("double")

    def __init__(self, name):
        super().__init__(name)
        self.log = []

    def update_hook(self):
        sa, a = self.a.read()
        status_b, b = self.b.read()
        sc = self.spare.read()
        self.log.append((sa, a, status_b, b, sc))
        if status_b == NewData and b == 13.0:
            raise ValueError("thirteen")
        if sa != NoData:
            for k in range(2):          # a port statement inside a loop body
                if k == 1:
                    self.out.write(SCALE * a + (b or 0.0))
        self.twice.write(2.0 * (a or 0.0))


class Sink(TaskContext):
    in_ = Input("double", name="in", event=True)
    queued = Input("double")

    def __init__(self, name):
        super().__init__(name)
        self.seen = []

    def update_hook(self):
        s, x = self.in_.read()
        q = self.queued.read()
        self.seen.append((s, x, q))


def _graph(fused):
    e = Engine(fused=fused)
    src, fast, mix, sink = (e.add(c) for c in (Source("src"), Source("fast"), Mix("mix"), Sink("sink")))
    for c, period in ((src, 0.002), (fast, 0.001), (mix, 0.001)):
        e.set_activity(c, Activity(period))
    connect(src.out, mix.a)
    connect(fast.out, mix.b)
    connect(mix.out, sink.in_)
    connect(mix.twice, sink.queued, ConnPolicy(type=ConnPolicy.BUFFER, size=3))
    got = []

    class Tap:
        def push(self, sample):
            got.append(sample)
    mix.twice.sinks.append(Tap())
    for c in (src, fast, mix, sink):
        c.configure()
        c.start()
    return e, mix, sink, got


def _run(fused):
    e, mix, sink, got = _graph(fused)
    for _ in range(20):
        e.step()
    return mix.log, sink.seen, got, mix.state.name, [m for _, _, m in e.exceptions]


def test_specialised_hooks_give_what_the_plain_schedule_gives():
    fused, plain = _run(True), _run(False)
    assert fused == plain
    log, seen, got, state, exceptions = fused
    assert state == "Exception" and exceptions and "thirteen" in exceptions[0]
    assert [entry[0] for entry in log[:3]] == [NewData, OldData, NewData]  # src: every other tick
    assert seen and got


def test_every_port_statement_of_the_hook_is_specialised():
    e, mix, sink, _ = _graph(True)
    hook = specialise(mix)
    assert hook is not None
    names = set(hook.__code__.co_freevars)
    assert {"__ip0", "__ch1", "__ip2", "__ch3", "__ip4"} <= names and "read" not in hook.__code__.co_names
    assert "write" not in hook.__code__.co_names             # both writes unrolled


def test_a_failing_specialised_hook_points_at_its_own_source_line():
    e, mix, _, _ = _graph(True)
    hook = specialise(mix)
    e.components["fast"].out.write(13.0)
    with pytest.raises(ValueError) as info:
        hook()
    frame = traceback.extract_tb(info.tb)[-1]
    assert frame.filename == __file__ and frame.line == 'raise ValueError("thirteen")'


def test_a_connection_made_after_the_first_tick_is_used():
    e, mix, sink, _ = _graph(True)
    e.step()
    extra = e.add(Sink("extra"))
    connect(mix.out, extra.in_)   # the schedule must be recompiled with the new channel
    extra.configure()
    extra.start()
    for _ in range(4):
        e.step()
    assert [x for s, x, _ in extra.seen if s == NewData] == [x for s, x, _ in sink.seen[-4:] if s == NewData]
    assert extra.seen


def test_hooks_that_cannot_be_copied_exactly_are_left_alone():
    exec_ns = {"TaskContext": TaskContext, "Output": Output}
    exec("class Generated(TaskContext):\n out = Output('double')\n"
         " def update_hook(self):\n  self.out.write(1.0)\n", exec_ns)

    patched = Source("patched")
    patched.update_hook = lambda: None
    for comp in (exec_ns["Generated"]("g"), patched, TaskContext("plain")):
        assert specialise(comp) is None


def test_a_hook_calling_super_keeps_its_class_cell():
    class Child(Source):
        def update_hook(self):
            super().update_hook()
            self.out.write(-self.out.last)

    child, sink = Child("child"), Sink("sink")
    connect(child.out, sink.in_)
    hook = specialise(child)
    hook()
    hook()
    assert child.n == 2 and child.out.last == -2.0
    assert sink.in_.read() == (NewData, -2.0)


def test_vector_samples_pass_by_reference_as_before():
    e, mix, sink, _ = _graph(True)
    hook = specialise(mix)
    v = np.array([1.0])
    mix.a.channels[0].value, mix.a.channels[0].new = v, True
    hook()
    assert mix.a.last is v


class Node(TaskContext):
    """Reads an event and a polled input, writes their sum plus its own count."""
    ev = Input("double", event=True)
    polled = Input("double")
    out = Output("double")

    def __init__(self, name):
        super().__init__(name)
        self.n = 0
        self.log = []

    def update_hook(self):
        self.n += 1
        se, e = self.ev.read()
        sp, p = self.polled.read()
        self.log.append((int(se), e, int(sp), p))
        self.out.write(self.n + (e or 0.0) + (p or 0.0))


@st.composite
def graphs(draw):
    """Up to 7 nodes; each input unconnected or fed by an earlier node, DATA or BUFFER."""
    n = draw(st.integers(2, 7))
    periods = draw(st.lists(st.sampled_from([0, 1, 2, 3]), min_size=n, max_size=n))
    periods[0] = draw(st.sampled_from([1, 2]))  # something must run on its own
    links = []
    for j in range(1, n):
        for port in ("ev", "polled"):
            if draw(st.booleans()):
                src = draw(st.integers(0, j - 1))
                kind = draw(st.sampled_from([ConnPolicy.DATA, ConnPolicy.BUFFER, ConnPolicy.CIRCULAR_BUFFER]))
                links.append((src, j, port, kind, draw(st.integers(1, 3))))
    return periods, links


def _random_run(fused, periods, links):
    e = Engine(fused=fused)
    nodes = [e.add(Node(f"n{i}")) for i in range(len(periods))]
    for node, period in zip(nodes, periods):
        e.set_activity(node, Activity(period * 0.001))
    for src, dst, port, kind, size in links:
        connect(nodes[src].out, getattr(nodes[dst], port), ConnPolicy(type=kind, size=size))
    for node in nodes:
        node.configure()
        node.start()
    for _ in range(12):
        e.step()
    return [node.log for node in nodes]


@settings(max_examples=examples(60), deadline=None)
@given(graphs())
def test_any_graph_runs_the_same_with_and_without_specialised_hooks(graph):
    assert _random_run(True, *graph) == _random_run(False, *graph)


def test_components_of_one_shape_share_the_compiled_code_and_not_their_ports():
    a, b, c = Source("a"), Source("b"), Source("c")
    sa, sb = Sink("sa"), Sink("sb")
    connect(a.out, sa.in_)
    connect(b.out, sb.in_)
    connect(c.out, sa.queued, ConnPolicy(type=ConnPolicy.BUFFER, size=2))
    ha, hb, hc = specialise(a), specialise(b), specialise(c)
    assert ha.__code__ is hb.__code__ and hc.__code__ is not ha.__code__
    ha()
    assert sa.in_.read() == (NewData, 1.0) and sb.in_.read() == (NoData, None)


def test_a_port_subclass_keeps_its_own_read_and_write():
    from deployer.core.ports import InputPort

    class Counting(InputPort):
        reads = 0

        def read(self):
            Counting.reads += 1
            return super().read()

    src, sink = Source("src"), Sink("sink")
    sink.in_ = Counting("in2", "double", sink, event=True)
    connect(src.out, sink.in_)
    hook = specialise(sink)
    if hook is not None:
        hook()
    else:
        sink.update_hook()
    assert Counting.reads == 1
