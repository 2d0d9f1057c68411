"""The RTT lifecycle: every transition from every state, hooks refusing and raising."""
import pytest

from deployer.core import Activity, Engine, State
from runtime_parts import Hooks


def make(state: State, **props) -> Hooks:
    c = Hooks("h")
    for k, v in props.items():
        c.property(k).set(v)
    if state >= State.Stopped:
        assert c.configure()
    if state >= State.Running:
        assert c.start()
    if state == State.RunTimeError:
        c.error()
    c.calls.clear()
    return c


@pytest.mark.parametrize("start,transition,end,hooks", [
    (State.PreOperational, "configure", State.Stopped, ["configure"]),
    (State.Stopped, "configure", State.Stopped, ["configure"]),
    (State.Running, "configure", State.Running, []),
    (State.PreOperational, "start", State.PreOperational, []),
    (State.Stopped, "start", State.Running, ["start"]),
    (State.Running, "start", State.Running, []),
    (State.Running, "stop", State.Stopped, ["stop"]),
    (State.RunTimeError, "stop", State.Stopped, ["stop"]),
    (State.Stopped, "stop", State.Stopped, []),
    (State.Stopped, "cleanup", State.PreOperational, ["cleanup"]),
    (State.Running, "cleanup", State.Running, []),
    (State.RunTimeError, "recover", State.Running, []),
    (State.Running, "recover", State.Running, []),
])
def test_transition_table(start, transition, end, hooks):
    c = make(start)
    getattr(c, transition)()
    assert c.state == end
    assert c.calls == hooks


@pytest.mark.parametrize("hook,transition,stays", [
    ("configure", "configure", State.PreOperational),
    ("start", "start", State.Stopped),
])
def test_a_hook_returning_false_refuses(hook, transition, stays):
    c = make(State.PreOperational if hook == "configure" else State.Stopped, refuse=[hook])
    assert getattr(c, transition)() is False
    assert c.state == stays
    assert "returned false" in c.last_error


def test_created_preoperational():
    assert Hooks("h").state == State.PreOperational


def test_exception_in_update_runs_stop_and_cleanup_and_reports():
    e = Engine()
    c = e.add(make(State.PreOperational, explode=["update"]))
    e.set_activity(c, Activity(0.001))
    c.configure(); c.start(); c.calls.clear()
    e.run(0.005)
    assert c.state == State.Exception
    assert c.calls == ["update", "stop", "cleanup", "exception"]
    assert e.exceptions and e.exceptions[0][1] == "h" and "update exploded" in e.exceptions[0][2]
    assert c.recover() and c.state == State.Stopped


def test_runtime_error_runs_error_hook_instead_of_update():
    e = Engine()
    c = e.add(make(State.PreOperational))
    e.set_activity(c, Activity(0.001))
    c.configure(); c.start(); c.error(); c.calls.clear()
    e.run(0.003)
    assert c.calls == ["error"] * 3
    c.recover(); c.calls.clear()
    e.run(0.002)
    assert c.calls == ["update"] * 2


def test_fatal_is_final():
    c = make(State.Running)
    c.fatal()
    assert c.state == State.FatalError
    assert not c.start() and not c.recover() and c.state == State.FatalError


def test_exception_in_configure_enters_exception():
    c = make(State.PreOperational, explode=["configure"])
    assert c.configure() is False
    assert c.state == State.Exception and "configure exploded" in c.last_error


def test_report_once_until_the_next_start(caplog):
    c = make(State.Running)
    with caplog.at_level("WARNING", logger="deployer"):
        assert c.report_once("nan", "input in has NaN")
        assert not c.report_once("nan", "input in has NaN")
        c.stop(); c.start()
        assert c.report_once("nan", "input in has NaN")
    assert [r.getMessage() for r in caplog.records].count("h: input in has NaN (reported once until the next start)") == 2


def test_report_once_until_the_next_configure_or_never(caplog):
    c = make(State.Running)
    with caplog.at_level("WARNING", logger="deployer"):
        assert c.report_once("range", "counter out of range", until="configure")
        assert c.report_once("cmd", "bad command", until="never")
        c.stop(); c.start()  # a restart forgets neither
        assert not c.report_once("range", "counter out of range", until="configure")
        assert not c.report_once("cmd", "bad command", until="never")
        c.stop(); assert c.configure(); c.start()  # a configure forgets only the first
        assert c.report_once("range", "counter out of range", until="configure")
        assert not c.report_once("cmd", "bad command", until="never")
        c.stop(); c.cleanup(); assert c.configure(); c.start()
        assert not c.report_once("cmd", "bad command", until="never")
    msgs = [r.getMessage() for r in caplog.records]
    assert msgs.count("h: counter out of range (reported once until the next configure)") == 2
    assert msgs.count("h: bad command (reported once)") == 1
    with pytest.raises(KeyError):
        c.report_once("x", "typo", until="stop")
