"""The fused schedule (one generated function per plan) runs exactly as the plain loop."""
import numpy as np
import pytest

from deployer.core import Activity, Engine, Input, NewData, Output, TaskContext, connect


class Counter(TaskContext):
    """Writes its tick count; fails once at a given count when asked to."""
    out = Output("doubles")
    fail_at = -1

    def __init__(self, name):
        super().__init__(name)
        self.n = 0
        self.log = []

    def update_hook(self):
        self.n += 1
        self.log.append(self.time())
        if self.n == self.fail_at:
            raise RuntimeError("boom")
        self.out.write(np.array([float(self.n)]))

    def error_hook(self):
        self.log.append(("error", self.time()))


class Relay(TaskContext):
    """Event-driven: doubles what arrives."""
    in_ = Input("doubles", name="in", event=True)
    out = Output("doubles")

    def __init__(self, name):
        super().__init__(name)
        self.log = []

    def update_hook(self):
        status, x = self.in_.read()
        if status == NewData:
            self.log.append((self.time(), float(x[0])))
            self.out.write(2.0 * x)


class Stepper(Counter):
    """Overrides step(): the engine must call it, not inline update_hook."""

    def step(self):
        self.log.append("custom")
        super().step()


def _deploy(fused):
    e = Engine(fused=fused)
    fast = e.add(Counter("fast"))
    slow = e.add(Counter("slow"))
    slow.fail_at = 7
    relay = e.add(Relay("relay"))
    slave = e.add(Counter("slave"))
    odd = e.add(Stepper("odd"))
    e.set_activity(fast, Activity(0.001))
    e.set_activity(slow, Activity(0.003))
    e.set_activity(odd, Activity(0.002))
    e.set_activity(slave, Activity(slave=True, master="fast"))
    connect(fast.out, relay.in_)
    for c in (fast, slow, relay, slave, odd):
        c.configure()
        c.start()
    return e, (fast, slow, relay, slave, odd)


def _run(fused):
    e, comps = _deploy(fused)
    for k in range(40):
        if k == 20:
            comps[3].error()      # the slave runs its error hook from now on
        if k == 25:
            comps[0].stop()       # the master stops: neither it nor its slave runs
        if k == 30:
            comps[0].start()
        e.step()
    return [c.log for c in comps], [(c.name, c.state.name) for c in comps], e.exceptions


def test_fused_and_plain_schedules_make_the_same_calls():
    fused, plain = _run(True), _run(False)
    assert fused == plain
    logs, states, exceptions = fused
    assert ("slow", "Exception") in states and len(exceptions) == 1
    assert logs[4][0] == "custom"                    # the overriding step() was called
    assert any(isinstance(x, tuple) and x[0] == "error" for x in logs[3])


def test_fused_schedule_is_rebuilt_when_the_graph_changes():
    e, (fast, *_rest) = _deploy(True)
    e.step()
    first = e._tick
    extra = e.add(Counter("extra"))
    e.set_activity(extra, Activity(0.001))
    extra.configure()
    extra.start()
    e.step()
    assert e._tick is not first and extra.n == 1


@pytest.mark.parametrize("fused", [True, False])
def test_both_schedules_give_the_event_chain_in_one_tick(fused):
    e, (fast, _, relay, *_rest) = _deploy(fused)
    e.step()
    assert relay.log == [(0.0, 1.0)]
