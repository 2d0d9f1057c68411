"""The deployer command end to end: scripts, overrides, timed statements, recording, errors."""
import csv
import subprocess
import sys
import textwrap

import pytest

from deployer.cli import main
from runtime_parts import CHAIN

HEAD = 'import("user_components")\nrequire("print")\n'


def script(tmp_path, body, name="s.ops"):
    p = tmp_path / name
    p.write_text(HEAD + textwrap.dedent(body))
    return str(p)


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)




def test_runs_a_chain_for_a_duration(tmp_path, capsys):
    assert main([script(tmp_path, CHAIN), "--duration", "0.01", "--quiet"]) == 0


def test_set_overrides_the_script_and_record_writes_csv(tmp_path):
    log = tmp_path / "log.csv"
    assert main([script(tmp_path, CHAIN), "--duration", "0.005", "--quiet", "--set", "Ramp.slope=[3.0]",
                 "--record", str(log), "--ports", "Ramp.out"]) == 0
    rows = list(csv.reader(open(log)))
    assert rows[0] == ["time", "Ramp.out[0]"]
    assert [float(v) for v in rows[-1]] == pytest.approx([0.004, 0.012])


def test_at_runs_a_statement_at_a_simulated_time(tmp_path, capsys):
    body = CHAIN + 'waitForInterrupt()\nprint.ln("slope ", Ramp.slope[0])\n'
    assert main([script(tmp_path, body), "--duration", "0.01", "--quiet", "--at", "0.005", "Ramp.scale(10.0)"]) == 0
    assert "slope 20" in capsys.readouterr().out


def test_finish_request_ends_the_run(tmp_path, capsys):
    body = CHAIN + "Ramp.stop_at = 0.02\nwaitForInterrupt()\nprint.ln(\"t done\")\n"
    assert main([script(tmp_path, body), "--quiet"]) == 0
    assert "t done" in capsys.readouterr().out


def test_scripts_share_components_and_os_variables(tmp_path, capsys):
    a = script(tmp_path, 'loadService("HARDWARE", "os")\nos.setenv("WHO", "first")\n'
               'loadComponent("Ramp", "USER::Ramp")\n', "a.ops")
    b = script(tmp_path, 'print.ln(os.getenv("WHO"), " ", Ramp.getState())\n', "b.ops")
    assert main(["-s", a, "-s", b, "--DeployerName", "HARDWARE", "--quiet"]) == 0
    assert "first PreOperational" in capsys.readouterr().out


def test_unknown_type_is_named_with_suggestion(tmp_path, capsys):
    p = script(tmp_path, 'loadComponent("R", "USER::Rmap")\n')
    assert main([p]) == 2
    err = capsys.readouterr().err
    assert "s.ops:3:1:" in err and "USER::Rmap" in err and "did you mean: USER::Ramp" in err


def test_unknown_port_and_property_are_named(tmp_path, capsys):
    p = script(tmp_path, CHAIN.replace('"Sink.in"', '"Sink.inn"'))
    assert main([p]) == 2
    assert "Sink has no port 'inn' (did you mean: in?)" in capsys.readouterr().err
    p = script(tmp_path, 'loadComponent("Ramp", "USER::Ramp")\nRamp.slop = array(1.0)\n')
    assert main([p]) == 2
    assert "slope" in capsys.readouterr().err


def test_wrong_property_type_is_refused(tmp_path, capsys):
    p = script(tmp_path, 'loadComponent("Ramp", "USER::Ramp")\nRamp.stop_at = "soon"\n')
    assert main([p]) == 2
    assert "Ramp.stop_at expects double, got string 'soon'" in capsys.readouterr().err


def test_failing_start_names_component_and_reason(tmp_path, capsys):
    p = script(tmp_path, 'loadComponent("Sink", "USER::Sink")\nSink.configure()\nSink.start()\n')
    assert main([p]) == 2
    err = capsys.readouterr().err
    assert "s.ops:5:1:" in err and "Sink: input 'in' is not connected" in err


def test_type_mismatch_at_connect(tmp_path, capsys):
    body = CHAIN.replace('connect("Sink.in", "Ramp.out"', 'connect("Sink.twist", "Ramp.out"')
    assert main([script(tmp_path, body)]) == 2
    assert "types differ" in capsys.readouterr().err


def test_topic_stream_between_components(tmp_path, capsys):
    body = """
    loadComponent("Src", "USER::TwistSource")
    setActivity("Src", 0.001, LowestPriority, ORO_SCHED_OTHER)
    loadComponent("Sink", "USER::Sink")
    Src.configure(); Sink.configure()
    stream("Src.out", ros.topic("/cmd_vel"))
    stream("Sink.twist", ros.topic("/cmd_vel"))
    Src.start()
    waitForInterrupt()
    print.ln("vx ", Sink.twist.read().linear.x)
    """
    assert main([script(tmp_path, body), "--duration", "0.003", "--quiet"]) == 0
    assert "vx 0.5" in capsys.readouterr().out


def test_component_failure_is_reported_rest_keeps_running(tmp_path, capsys):
    body = CHAIN + """
    loadComponent("B", "USER::Broken")
    setActivity("B", 0.001, LowestPriority, ORO_SCHED_OTHER)
    B.configure(); B.start()
    waitForInterrupt()
    print.ln("sink is ", Sink.getState())
    """
    log = tmp_path / "log.csv"
    status = main([script(tmp_path, body), "--duration", "0.01", "--quiet", "--record", str(log),
                   "--ports", "B.out,Ramp.out"])
    captured = capsys.readouterr()
    assert status == 1
    assert "component B failed at t=0.0020 s" in captured.err and "sensor unplugged" in captured.err
    rows = list(csv.reader(open(log)))
    assert len(rows) == 11 and float(rows[-1][1]) == 3.0  # the last sample before the fault is kept


def test_no_traceback_without_debug(tmp_path):
    p = script(tmp_path, 'loadComponent("R", "USER::Ramp"\n')
    r = subprocess.run([sys.executable, "-m", "deployer.cli", p], capture_output=True, text=True,
                       cwd=str(tmp_path))
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and "s.ops:3:" in r.stderr and "^" in r.stderr


def test_help():
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0


def test_profile_prints_where_the_tick_goes(tmp_path, capsys):
    assert main([script(tmp_path, CHAIN), "--duration", "0.01", "--quiet", "--profile"]) == 0
    out = capsys.readouterr().out
    assert "profile: 10 ticks of 1 ms" in out
    assert {"Ramp", "Sink"} <= {line.split()[0] for line in out.splitlines() if line.startswith("  ")}


# -- OCL's command line: `deployer HARDWARE -s soem.ops -s base_controller.ops -l Warning` --------
def test_ocl_form_the_first_argument_names_the_deployer(tmp_path, monkeypatch, capsys):
    a = write(tmp_path, "a.ops", 'loadService("HARDWARE", "os")\nos.setenv("X", "1")\n')
    b = write(tmp_path, "b.ops", 'require("print")\nprint.ln("name ", HARDWARE.getName())\n')
    monkeypatch.chdir(tmp_path)
    assert main(["HARDWARE", "-s", a, "-s", b, "-l", "Warning"]) == 0
    assert "name HARDWARE" in capsys.readouterr().out


@pytest.mark.parametrize("argv, words", [
    (["HARDWARE", "--DeployerName", "OTHER", "-s", "x.ops"], "two names for the deployer"),
    (["-l", "Loud", "x.ops"], "unknown log level 'Loud'"),
    (["subdir/HARDWARE", "-s", "x.ops"], "subdir/HARDWARE: no such script"),
])
def test_ambiguous_or_wrong_ocl_arguments_are_clear_errors(tmp_path, monkeypatch, capsys, argv, words):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err


def test_a_file_that_could_be_the_name_is_ambiguous(tmp_path, monkeypatch, capsys):
    write(tmp_path, "HARDWARE", "")
    write(tmp_path, "a.ops", "")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit):
        main(["HARDWARE", "-s", "a.ops"])
    assert "is a file here and also reads as the deployer's name" in capsys.readouterr().err


@pytest.mark.parametrize("level, shown", [("Info", True), ("Warning", False), ("warning", False),
                                          ("Debug", True), ("Never", False)])
def test_log_level_is_ocls(tmp_path, caplog, level, shown):
    a = write(tmp_path, "a.ops", 'loadComponent("G", "MATH::Gain")\n')
    assert main([a, "-l", level]) == 0
    assert any("nothing periodic to run" in r.getMessage() for r in caplog.records) == shown


COMPONENT = '''
from deployer.core import Output, Property, TaskContext, component

@component("{name}")
class Thing(TaskContext):
    """A user's first component."""
    value = Property("double", 1.5, "what it writes")
    out = Output("double")

    def update_hook(self):
        self.out.write(self.value)
'''


@pytest.mark.parametrize("where", ["beside the script", "in the working folder"])
def test_a_users_own_module_imports_from_beside_the_script_or_the_working_folder(tmp_path, monkeypatch,
                                                                               capsys, where):
    pkg_root = tmp_path / ("project" if where == "beside the script" else "cwd")
    pkg = pkg_root / f"mypkg_{where.split()[-1]}"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "components.py").write_text(COMPONENT.format(name=f"MYPKG::Thing{len(where)}"))
    scripts = tmp_path / "project"
    scripts.mkdir(exist_ok=True)
    (scripts / "first.ops").write_text(textwrap.dedent(f"""
        import("{pkg.name}.components")
        require("print")
        loadComponent("T", "MYPKG::Thing{len(where)}")
        T.configure()
        T.start()
        T.update()
        print.ln("value ", T.out.last())
    """))
    monkeypatch.chdir(tmp_path / "cwd" if where != "beside the script" else tmp_path)
    assert main([str(scripts / "first.ops")]) == 0
    assert "value 1.5" in capsys.readouterr().out


def test_registering_a_library_type_again_warns(caplog):
    from deployer.core import TaskContext, component
    from deployer.core.registry import component_type
    original = component_type("MATH::Gain")
    try:
        with caplog.at_level("WARNING", logger="deployer"):
            @component("MATH::Gain")
            class Gain(TaskContext):
                pass
        [msg] = [r.getMessage() for r in caplog.records if "registers it again" in r.getMessage()]
        assert "component type MATH::Gain was blocks.math.gain.Gain" in msg and "MYPKG::Gain" in msg
    finally:
        component("MATH::Gain")(original)


@pytest.mark.parametrize("argv, words", [
    (["myscrpt"], "no script given: 'myscrpt' is not a file, so it reads as the deployer's name"),
    (["myscrpt", "a.ops"], "then give the scripts with -s ('deployer myscrpt -s a.ops')"),
])
def test_a_misspelt_script_is_not_silently_taken_for_a_name(tmp_path, monkeypatch, capsys, argv, words):
    write(tmp_path, "a.ops", "")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2 and words in capsys.readouterr().err


def test_interactive_realtime_opens_the_console_live_even_with_a_waiting_script(tmp_path, monkeypatch, capsys):
    import io
    import time as time_

    sessions = []

    class Slow(io.StringIO):
        def readline(self, *a):
            # the next line once the deployment has advanced on the wall clock (a loaded
            # machine may take a while to start it; a console that blocked it never would)
            t0 = time_.monotonic()
            while sessions[0].engine.now() <= 0.0 and time_.monotonic() - t0 < 30.0:
                time_.sleep(0.01)
            return super().readline(*a)
    path = script(tmp_path, CHAIN + 'waitForInterrupt()\nprint.ln("after the wait: ", Ramp.out.last()[0] > 0.0)\n')
    monkeypatch.setattr("sys.stdin", Slow("time\nquit\n"))
    assert main([path, "-i", "--realtime", "-l", "Error"], setup=sessions.append) == 0
    out = capsys.readouterr().out
    assert "the deployment runs meanwhile" in out
    shown = [float(line.split()[0]) for line in out.splitlines() if line.endswith(" s") and line[0].isdigit()]
    assert shown and shown[0] > 0.0               # it ran on the wall clock while the console read
    assert "after the wait: true" in out           # the rest of the script, after quit


def test_no_jit_runs_the_same_script_interpreted(tmp_path, capsys, monkeypatch):
    import deployer.session as session
    engines = []
    real = session.Engine

    def recording(*args, **kw):
        engines.append(real(*args, **kw))
        return engines[-1]

    monkeypatch.setattr(session, "Engine", recording)
    body = CHAIN + 'waitForInterrupt()\nprint.ln("slope ", Ramp.slope[0])\n'
    assert main([script(tmp_path, body), "--duration", "0.01", "--quiet", "--no-jit"]) == 0
    assert "slope 2" in capsys.readouterr().out
    assert engines and engines[0].jit is False
