"""The interactive console: ls, cd, run, reading ports, statements, errors."""
import io
import textwrap

from deployer import Session
from deployer.console import Console


def test_console_session(tmp_path):
    session = _ramp(tmp_path)
    commands = "ls\nls Ramp\nrun 0.01\nRamp.out\ncd Ramp\nstop_at = 1.5\nstop_at\nRamp.nope\nquit\n"
    out = io.StringIO()
    Console(session, io.StringIO(commands), out).loop()
    text = out.getvalue()
    assert "Ramp" in text and "USER::Ramp" in text and "Running" in text
    assert "double   stop_at = 0.0 [s]" in text
    assert "out (not connected)" in text or "out (connected)" in text
    assert "Ramp.out = [0.009]" in text
    assert "1.5" in text
    assert "Ramp has no" in text and "nope" in text
    session.close()


def _ramp(tmp_path):
    p = tmp_path / "s.ops"
    p.write_text(textwrap.dedent("""
        import("user_components")
        loadComponent("Ramp", "USER::Ramp")
        setActivity("Ramp", 0.001, HighestPriority, ORO_SCHED_RT)
        Ramp.configure()
        Ramp.start()
    """))
    session = Session()
    session.load(p)
    return session


class _SlowInput(io.StringIO):
    """Lines that come in while the deployment runs: a pause before each."""

    def readline(self, *args):
        import time
        time.sleep(0.05)
        return super().readline(*args)


def test_a_live_console_inspects_the_deployment_while_it_runs(tmp_path):
    session = _ramp(tmp_path)
    out = io.StringIO()
    Console(session, _SlowInput("time\nRamp.out\nRamp.slope = array(3.0)\nrun 1\ntime\nquit\n"), out,
            live=True).loop()
    text = out.getvalue()
    times = [float(line.split()[0]) for line in text.splitlines() if line.endswith(" s") and line[0].isdigit()]
    assert len(times) == 2 and times[1] > times[0] >= 0    # it ran between the two readings
    assert "Ramp.out = [" in text and "runs live already" in text
    assert session.component("Ramp").slope.tolist() == [3.0]
    assert session.engine.finish_reason == "console finished: quit"
    session.close()


def test_completion_of_components_and_their_members(tmp_path):
    session = _ramp(tmp_path)
    c = Console(session, io.StringIO(""), io.StringIO())
    assert "Ramp" in c.completions("Ra") and "run" in c.completions("ru")
    assert c.completions("Ramp.sl") == ["Ramp.slope"]
    assert {"Ramp.out", "Ramp.start", "Ramp.stop_at"} <= set(c.completions("Ramp."))
    assert c.completions("Nope.x") == []
    session.close()
