"""Nothing lost: the recorders (Signal::Tracing, the deployer's --record) hold every
sample up to a component failure, a safety trip or Ctrl-C, on disk at that moment; a
failing component takes neither the recorder nor the rest of the graph down."""
from __future__ import annotations

import csv
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

from blocks.signal.tracing import Tracing
from blocks.supervisory.safety import Safety
from deployer.cli import main
from deployer.core import Activity, ConnPolicy, Engine, State, TaskContext, component, connect


class Ramp(TaskContext):
    """Writes [t, 2t] every tick."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.out = self.add_output("out", "doubles", size=2)

    def update_hook(self) -> None:
        t = self.time()
        self.out.write(np.array([t, 2 * t]))


class Bomb(TaskContext):
    """Raises ``kind`` once its time reaches ``at``."""

    def __init__(self, name: str, at: float, kind: type[BaseException] = RuntimeError) -> None:
        super().__init__(name)
        self.at, self.kind = at, kind

    def update_hook(self) -> None:
        if self.time() >= self.at - 1e-9:
            raise self.kind("boom")


@component("TESTSAFETY::Interrupter")
class Interrupter(TaskContext):
    """Raises KeyboardInterrupt (Ctrl-C) in the tick at ``at`` seconds."""
    from deployer.core import Property
    at = Property("double", 0.05, "when to interrupt", unit="s")

    def update_hook(self) -> None:
        if self.time() >= self.at - 1e-9:
            raise KeyboardInterrupt


def on_disk(path: Path) -> list[list[str]]:
    """The file's rows as another process would read them now (no flush, no close)."""
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def deploy(tmp_path: Path, *extra: TaskContext) -> tuple[Engine, Tracing, Path]:
    e = Engine()
    ramp = e.add(Ramp("ramp"))
    log = e.add(Tracing("log"))
    path = tmp_path / "trace.csv"
    log.vector_sizes = np.array([2.0])
    log.filename = str(path)
    e.set_activity(ramp, Activity(0.001))
    for c in extra:
        e.add(c)
        e.set_activity(c, Activity(0.001))
    assert log.configure()
    connect(ramp.out, log.inputs[0], ConnPolicy())
    for c in [ramp, log, *extra]:
        c.configure() if c.state == State.PreOperational else None
        assert c.start()
    return e, log, path


def test_a_failing_component_flushes_the_recorders_and_takes_nothing_down(tmp_path):
    e, log, path = deploy(tmp_path, Bomb("bomb", at=0.05))
    seen: list[list[list[str]]] = []
    e.tick_hooks.append(lambda t: seen.append(on_disk(path)) if e.exceptions and len(seen) == 0 else None)
    e.run(0.1)
    assert e.exceptions and e.exceptions[0][1] == "bomb"
    # at the failure, the file on disk held every row up to the tick before it
    rows = seen[0]
    assert rows[0] == ["time", "ramp.out[0]", "ramp.out[1]"]
    assert float(rows[-1][0]) >= 0.049
    # the recorder and the rest kept running after it
    assert log.state == State.Running and e.components["ramp"].state == State.Running
    e.shutdown()
    rows = on_disk(path)
    assert [float(r[0]) for r in rows[1:]] == [k / 1000 for k in range(100)]


def test_a_safety_trip_flushes_the_recorders(tmp_path):
    safety = Safety("safety")
    safety.Nj, safety.Nm = 2, 0
    safety.maxJointErrors = np.array([0.1, 0.1])
    safety.maxConSatTime = 1.0
    e, log, path = deploy(tmp_path)
    e.add(safety)
    e.set_activity(safety, Activity(0.001))
    connect(e.components["ramp"].out, safety.jointErrors, ConnPolicy())   # |2t| > 0.1 from t = 0.051
    assert safety.configure() and safety.start()
    at_trip: list[list[list[str]]] = []
    e.tick_hooks.append(lambda t: at_trip.append(on_disk(path)) if safety.tripped and not at_trip else None)
    e.run(0.2)
    assert safety.tripped and at_trip
    assert float(at_trip[0][-1][0]) >= 0.05
    e.shutdown()


def test_ctrl_c_keeps_every_row_of_tracing_and_record(tmp_path):
    script = tmp_path / "interrupt.ops"
    record = tmp_path / "record.csv"
    trace = tmp_path / "trace.csv"
    script.write_text(textwrap.dedent(f"""
        loadComponent("src", "SOURCES::SineWave")
        setActivity("src", 0.001, 0, 0)
        src.frequency = array(1.0)
        src.amplitude = array(1.0)
        src.phase = array(0.0)
        src.bias = array(0.0)
        src.configure
        loadComponent("log", "Signal::Tracing")
        log.vector_sizes = array(1.0)
        log.filename = "{trace}"
        log.configure
        connect("src.out", "log.in1", ConnPolicy())
        loadComponent("ctrlc", "TESTSAFETY::Interrupter")
        setActivity("ctrlc", 0.001, 0, 0)
        ctrlc.at = 0.25
        ctrlc.configure
        src.start
        log.start
        ctrlc.start
        waitForInterrupt()
    """))
    # 130: interrupted, as a shell reports Ctrl-C (the components were stopped all the same)
    assert main([str(script), "--quiet", "--duration", "1.0", "--record", str(record),
                 "--ports", "src.out"]) == 130
    traced = on_disk(trace)
    recorded = on_disk(record)
    # every tick before the interrupted one, in both files, nothing cut half-way
    assert [float(r[0]) for r in traced[1:]] == [k / 1000 for k in range(len(traced) - 1)]
    assert float(traced[-1][0]) >= 0.249
    assert all(len(r) == len(recorded[0]) for r in recorded) and float(recorded[-1][0]) >= 0.249


def test_a_tracing_restarted_after_a_trip_appends_instead_of_overwriting(tmp_path):
    e, log, path = deploy(tmp_path)
    e.run(0.01)
    log.stop()                  # a supervisor stopping the part after a trip
    assert len(on_disk(path)) == 11
    e.run(0.01)
    assert log.start()          # RESET, START
    e.run(0.01)
    e.shutdown()
    times = [float(r[0]) for r in on_disk(path)[1:]]
    assert times[:10] == [k / 1000 for k in range(10)] and times[-1] >= 0.029 and len(times) == 20


def test_a_process_that_dies_after_a_trip_leaves_the_rows_before_it_on_disk(tmp_path):
    # os._exit: no shutdown, no atexit, no flush at exit: only the flush at the trip helps
    path = tmp_path / "trace.csv"
    code = textwrap.dedent(f"""
        import os, sys
        import numpy as np
        sys.path[:0] = {[str(Path(__file__).parent)]!r}
        from test_nothing_lost import deploy_for_subprocess
        deploy_for_subprocess({str(tmp_path)!r})
        os._exit(3)
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 3, done.stderr
    rows = on_disk(path)
    assert rows[0] == ["time", "ramp.out[0]", "ramp.out[1]"]
    assert float(rows[-1][0]) >= 0.049


def deploy_for_subprocess(tmp: str) -> None:
    """Run a trace with a Safety that trips at t = 0.051 s, then return (the caller dies)."""
    safety = Safety("safety")
    safety.Nj, safety.Nm = 2, 0
    safety.maxJointErrors = np.array([0.1, 0.1])
    e, log, path = deploy(Path(tmp))
    e.add(safety)
    e.set_activity(safety, Activity(0.001))
    connect(e.components["ramp"].out, safety.jointErrors, ConnPolicy())
    assert safety.configure() and safety.start()
    e.run(0.08)
    assert safety.tripped
