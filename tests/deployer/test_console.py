"""The interactive console: ls, cd, run, reading ports, statements, errors."""
import io
import textwrap

from deployer import Session
from deployer.console import Console


def test_console_session(tmp_path):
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
