"""Grammar-based fuzzing of the deployer's command line and scripts (issue 14.7): whatever
a user types, the outcome is exit 0, 1 or 2, never a traceback, and no file is written
outside the working folder (a script may name a path outside it on purpose: scripts are
trusted code, so the grammar names only the working folder and a robot's folders that do
not exist here)."""
from __future__ import annotations

import os
from pathlib import Path

from hypothesis import HealthCheck, event, given, settings, strategies as st

from budget import examples
from deployer.cli import main

TYPES = ["MATH::Gain", "MATH::Addition", "MATH::MatrixTransform", "SOURCES::ConstantSignal",
         "SOURCES::SineWave", "FILTERS::SecondOrderLowPasses", "SUPERVISORY::Safety", "Signal::Tracing",
         "Signal::TraceCrash", "MATH::Gian", "NOPE::Thing"]
NAMES = ["A", "B", "Gain", "x y", "a.b", "HARDWARE", "Deployer", ""]
PROPS = ["vectorsize", "vector_size", "gain", "value", "Nrows", "filename", "buffersize", "nope",
         "NJ", "maxJointErrors", "vector_sizes", "frequency", "amplitude"]
VALUES = ["1", "2", "-1", "0.0/0.0", "1e308", "array(1.0)", "array(3)", "ints(3)", "array(1.0, 2.0)",
          'strings("a")', '"out.csv"', '"/proc/x/y.csv"', "true", "array(0.0/0.0, 1.0)"]
PORTS = ["A.out", "A.in", "B.in", "B.out", "A.in1_ev", "Gain.out", "A.nope", "nope"]

name = st.sampled_from(NAMES)
statement = st.one_of(
    st.builds(lambda n, t: f'loadComponent("{n}", "{t}")', name, st.sampled_from(TYPES)),
    st.builds(lambda n, p: f'setActivity("{n}", {p}, HighestPriority, ORO_SCHED_RT)', name,
              st.sampled_from(["0.0", "0.001", "0.01", "-1", "0.0/0.0", "1e-9"])),
    st.builds(lambda n, p, v: f"{n}.{p} = {v}", st.sampled_from(["A", "B", "Gain"]), st.sampled_from(PROPS),
              st.sampled_from(VALUES)),
    st.builds(lambda n, op: f"{n}.{op}", st.sampled_from(["A", "B", "Gain"]),
              st.sampled_from(["configure", "start()", "stop", "cleanup()", "configure()"])),
    st.builds(lambda a, b: f'connect("{a}", "{b}", ConnPolicy())', st.sampled_from(PORTS), st.sampled_from(PORTS)),
    st.sampled_from(['require("print")', 'print.ln("x")', 'loadService("HARDWARE", "os")',
                     'os.setenv("K", "v")', "var int i = 0", "while i < 3 { i = i + 1 }",
                     'runScript("missing.ops")', 'import("rtt_ros")', 'import("no.such.module")',
                     "waitForInterrupt()", "{{{", "var array a = array(3)\na[5] = 1.0", ";;"]),
)
#: Working deployments the random statements then change, so that most runs get past
#: the first lines (a wholly random script mostly fails at once, with exit 2).
PREFIXES = [
    "",
    """loadComponent("B", "SOURCES::ConstantSignal")
setActivity("B", 0.001, HighestPriority, ORO_SCHED_RT)
B.vector_size = 2
B.value = array(1.0, 2.0)
B.configure
loadComponent("A", "MATH::Gain")
A.vectorsize = 2
A.gain = array(2.0, 3.0)
A.configure
connect("B.out", "A.in", ConnPolicy())
B.start
A.start""",
    """loadComponent("B", "SOURCES::SineWave")
setActivity("B", 0.001, HighestPriority, ORO_SCHED_RT)
B.vector_size = 1
B.frequency = array(5.0)
B.amplitude = array(1.0)
B.phase = array(0.0)
B.bias = array(0.0)
B.configure
loadComponent("A", "Signal::TraceCrash")
A.vector_sizes = array(1.0)
A.buffersize = 100
A.filename = "/home/amigo/ros/data/crash.dat"
A.configure
connect("B.out", "A.in1", ConnPolicy())
B.start
A.start""",
]
script = st.tuples(st.sampled_from(PREFIXES), st.lists(statement, min_size=0, max_size=8)).map(
    lambda t: "\n".join([t[0], *t[1]]))

option = st.one_of(
    st.tuples(st.just("--duration"), st.sampled_from(["0.01", "0", "-1", "nan", "inf", "x", "0.02"])),
    st.tuples(st.just("--set"), st.builds(lambda n, p, v: f"{n}.{p}={v}", st.sampled_from(["A", "B", "Nope"]),
                                          st.sampled_from(PROPS), st.sampled_from(["1", "[1.0]", "x", "1e308", ""]))),
    st.tuples(st.just("--set"), st.sampled_from(["novalue", "=1", "A.=1"])),
    st.tuples(st.just("--at"), st.sampled_from(["0.005", "-1", "nan", "100"]),
              st.sampled_from(["A.stop()", "A.gain = array(0.0/0.0)", "{{", 'Nope.x()'])),
    st.tuples(st.just("--record"), st.sampled_from(["rec.csv", "sub/rec.csv", "/proc/no/rec.csv", "/dev/full"])),
    st.tuples(st.just("--ports"), st.sampled_from(["A.out", "A.nope,B.out", ",", "x"])),
    st.tuples(st.just("--record-period"), st.sampled_from(["0.001", "0", "-1", "abc"])),
    st.tuples(st.just("-l"), st.sampled_from(["Warning", "Debug", "Loud", "never"])),
    st.tuples(st.just("--DeployerName"), st.sampled_from(["HARDWARE", "bad name", "x\ny"])),
    st.tuples(st.sampled_from(["--seed", "--profile"]), st.sampled_from(["1", "x", "0"])),
    st.tuples(st.sampled_from(["--quiet", "--version", "--list-scripts", "--bogus"])),
)


@settings(max_examples=examples(80), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(first=st.sampled_from(["s.ops", "HARDWARE", "missing.ops", "-s"]), body=script,
       options=st.lists(option, max_size=5))
def test_every_command_line_ends_in_0_1_or_2_without_a_traceback_or_a_stray_file(
        tmp_path_factory, capsys, first, body, options):
    outside = tmp_path_factory.mktemp("outside")
    work = outside / "work"
    work.mkdir()
    (work / "s.ops").write_text(body)
    argv = [first] if first != "-s" else ["-s", "s.ops"]
    if first == "HARDWARE":
        argv += ["-s", "s.ops"]
    for opt in options:
        argv += list(opt)
    if "--duration" not in argv:
        argv += ["--duration", "0.01"]       # a script without periodic components ends at once
    here = os.getcwd()
    os.chdir(work)
    try:
        try:
            status = main(argv)
        except SystemExit as exc:      # argparse refuses with exit 2, --version/--help with 0
            status = exc.code
    finally:
        os.chdir(here)
    err = capsys.readouterr().err
    event(f"exit {status}")
    assert status in (0, 1, 2), (argv, body, status, err)
    assert "Traceback" not in err, (argv, body, err)
    assert sorted(p.name for p in Path(outside).iterdir()) == ["work"], (argv, body)
