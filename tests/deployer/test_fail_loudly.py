"""Failures that must not exit 0 (issue 14.4), signals and a bounded loss of the record
(14.5). Each case runs the real command line; the long ones a real subprocess."""
from __future__ import annotations

import csv
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from deployer.cli import main, parse_value
from runtime_parts import CHAIN

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def chain(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "chain.ops").write_text('import("user_components")\n' + CHAIN)
    return "chain.ops"


def run(argv, capsys):
    try:
        status = main(argv)
    except SystemExit as exc:   # argparse's refusals
        status = exc.code
    out = capsys.readouterr()
    assert "Traceback" not in out.err
    return status, out.err


@pytest.mark.parametrize("item, words", [
    ("Rmap.slope=[1.0]", "has no component 'Rmap' (did you mean: Ramp?)"),
    ("Ramp.slop=[1.0]", "component Ramp (set Ramp.slop) has no property 'slop' (did you mean: slope?)"),
])
def test_a_set_naming_what_does_not_exist_is_an_error_before_the_run(chain, capsys, item, words):
    status, err = run([chain, "--duration", "0.01", "--set", item], capsys)
    assert status == 2 and words in err


def test_a_failing_at_statement_ends_with_a_summary_and_exit_1(chain, capsys):
    status, err = run([chain, "--duration", "0.05", "--at", "0.01", "Ramp.slope = array(0.0/0.0)",
                       "--at", "0.02", 'Ramp.nope()'], capsys)
    assert status == 1
    assert "2 scheduled statement(s) failed" in err
    assert "slope[0] = nan is not a finite number: refused while Ramp runs; it stays [2]" in err
    assert "Ramp has no" in err and "nope" in err


def test_a_misspelt_fault_injection_fails_the_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    status, err = run([str(ROOT / "sergio" / "base.ops"), "--duration", "0.05", "-l", "Error",
                       "--at", "0.01", 'Soem.injectFault("wheel_lifed", "wheel1", 0.02, 0.01)'], capsys)
    assert status == 1 and "wheel_lifed" in err and "1 scheduled statement(s) failed" in err


@pytest.mark.parametrize("argv, words", [
    (["--duration", "-1"], "--duration '-1': expected a finite number of seconds >= 0"),
    (["--duration", "nan"], "--duration 'nan'"),
    (["--duration", "inf"], "--duration 'inf'"),
    (["--at", "-0.5", "Ramp.stop()"], "--at time '-0.5'"),
    (["--at", "nan", "Ramp.stop()"], "--at time 'nan'"),
    (["--duration", "1", "--at", "2", "Ramp.stop()"], "after the end of the run (--duration 1)"),
    (["--record-period", "0"], "--record-period '0'"),
    (["--record", "/proc/not/here.csv"], "--record /proc/not/here.csv: cannot write there"),
    (["--DeployerName", "bad name"], "--DeployerName: component name 'bad name': a space is not allowed"),
])
def test_impossible_times_and_places_are_refused_before_deploying(chain, capsys, argv, words):
    status, err = run([chain, *argv], capsys)
    assert status == 2 and words in err
    assert not Path("here.csv").exists()


@pytest.mark.parametrize("period", ["0.0/0.0", "-0.001", "0.0000001"])
def test_set_activity_refuses_nan_negative_and_sub_microsecond_periods(chain, capsys, period):
    Path("bad.ops").write_text('import("user_components")\n' + CHAIN.replace('setActivity("Ramp", 0.001,', f'setActivity("Ramp", {period},'))
    status, err = run(["bad.ops", "--duration", "0.01"], capsys)
    assert status == 2 and "the period must be 0 (event-driven) or a finite number of seconds of at least 1e-06" in err


def test_a_full_disk_stops_the_run_with_a_clear_error(chain, capsys):
    status, err = run([chain, "--duration", "5", "--record", "/dev/full"], capsys)
    assert status == 1 and "writing the record /dev/full failed: No space left on device" in err


def test_yaml_numbers_without_a_dot_are_numbers():
    # YAML 1.1 reads 1e308 as a string; a limit given so must not read as "a list of 4 elements"
    assert parse_value("[1e308, 1.0, 2E-3, 5]") == [1e308, 1.0, 2e-3, 5]
    assert parse_value("1e308") == 1e308 and parse_value("abc") == "abc" and parse_value("nan") == "nan"


# -- signals and the record ------------------------------------------------------------------
RECORDED = """import("user_components")
loadComponent("Ramp", "USER::Ramp")
setActivity("Ramp", 0.001, HighestPriority, ORO_SCHED_RT)
Ramp.slope = array(1.0)
Ramp.configure
Ramp.start
"""


def _spawn(tmp_path, *args):
    """The deployer command in its own process, in ``tmp_path``."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(ROOT / "tests")])}
    return subprocess.Popen([sys.executable, "-m", "deployer.cli", *args], cwd=tmp_path, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _deployer(tmp_path, *extra):
    (tmp_path / "rec.ops").write_text(RECORDED)
    return _spawn(tmp_path, "rec.ops", "--record", "rec.csv", "--duration", "600", "--quiet", *extra)


def _terminate(proc, path):
    """SIGTERM once ``path`` holds rows; the process's (stdout, stderr)."""
    try:
        _wait_for(path, 50)
        proc.send_signal(signal.SIGTERM)
        return proc.communicate(timeout=60)
    finally:
        proc.kill()


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def _wait_for(path, rows, timeout=60.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        try:        # the command line's probe creates and removes the file before the run
            if path.stat().st_size > 0 and len(_rows(path)) > rows:
                return
        except FileNotFoundError:
            pass
        time.sleep(0.02)
    raise AssertionError(f"{path} did not reach {rows} rows")


def test_sigterm_is_handled_like_ctrl_c(tmp_path):
    proc = _deployer(tmp_path)
    _, err = _terminate(proc, tmp_path / "rec.csv")
    assert proc.returncode == 143 and "terminated (SIGTERM)" in err and "Traceback" not in err
    rows = _rows(tmp_path / "rec.csv")
    assert all(len(r) == 2 for r in rows)                   # flushed, every row whole
    t = [float(r[0]) for r in rows[1:]]
    assert all(math.isclose(b - a, 0.001) for a, b in zip(t, t[1:]))


def test_sigterm_in_the_first_scripts_wait_ends_the_command(tmp_path):
    """OCL runs the next -s script after Ctrl-C in a wait; SIGTERM ends the command."""
    (tmp_path / "rec.ops").write_text(RECORDED + "waitForInterrupt()\n")
    (tmp_path / "next.ops").write_text('require("print")\nprint.ln("the next script ran")\n')
    proc = _spawn(tmp_path, "-s", "rec.ops", "-s", "next.ops", "--record", "rec.csv", "--quiet")
    out, err = _terminate(proc, tmp_path / "rec.csv")
    assert proc.returncode == 143 and "the next script ran" not in out and "Traceback" not in err


def test_sigkill_leaves_the_rows_so_far_each_whole(tmp_path):
    """A slow record (10 rows a simulated second) would sit in a 64 kB buffer for minutes;
    pushed by wall time, its rows are in the file while the process runs, and a kill
    leaves whole rows. (The 0.1 s bound itself is tested on a fake clock.)"""
    proc = _deployer(tmp_path, "--record-period", "0.1")
    path = tmp_path / "rec.csv"
    try:
        _wait_for(path, 5)
        proc.kill()
        proc.communicate(timeout=60)
    finally:
        proc.kill()
    rows = _rows(path)
    assert rows[0] == ["time", "Ramp.out[0]"] and len(rows) > 5 and all(len(r) == 2 for r in rows)
    float(rows[-1][0]), float(rows[-1][1])                 # the last row is whole
