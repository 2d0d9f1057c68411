"""deployer.Session: the one way to run a deployment from Python (the CLI uses it too)."""
from __future__ import annotations

import textwrap

import numpy as np
import pytest

from deployer import RunLog, Session
from deployer.core.errors import DeployerError
from deployer.core.lifecycle import State

SCRIPT = """import("user_components")
require("print")
loadComponent("Ramp", "USER::Ramp")
setActivity("Ramp", 0.001, HighestPriority, ORO_SCHED_RT)
Ramp.slope = array(2.0)
Ramp.configure
Ramp.start
print.ln("before the wait")
waitForInterrupt()
print.ln("after the run, t=", Ramp.out.last()[0] / 2.0)
"""


@pytest.fixture
def script(tmp_path):
    p = tmp_path / "ramp.ops"
    p.write_text(SCRIPT)
    return p


def test_load_run_record_and_the_rest_of_the_script_after_the_run(script):
    said = []
    with Session(name="HARDWARE", out=said.append) as s:
        s.load(script)
        assert said == ["before the wait"] and s.waiting
        s.set("Ramp.slope", [3.0])                     # a running component: a checked write
        log = s.run(duration=0.01, record=["Ramp.out"])
        assert s.component("HARDWARE") is s.deployer
    assert isinstance(log, RunLog) and len(log) == 10
    assert log.columns == ["time", "Ramp.out[0]"]
    data = log.to_numpy()
    np.testing.assert_allclose(data[:, 0], np.arange(10) * 0.001)
    np.testing.assert_allclose(log["Ramp.out"][:, 0], 3.0 * data[:, 0])
    assert said[-1].startswith("after the run, t=0.")   # the rest ran after the run
    assert log.finish_reason == "duration of 0.01 s reached"
    assert s.component("Ramp").state == State.PreOperational     # closed: stopped, cleaned up


def test_to_pandas_has_the_recorders_columns(script):
    pd = pytest.importorskip("pandas")
    with Session() as s:
        s.load(script)
        df = s.run(0.005, record=["Ramp.out"]).to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == ["time", "Ramp.out[0]"]


def test_set_before_load_pins_and_at_runs_statements(script):
    with Session() as s:
        s.set("Ramp.slope", [5.0])                      # wins over the script's 2.0
        s.at(0.005, "Ramp.slope = array(7.0)")          # the pin wins again
        s.at(0.006, lambda session: session.failures.append((0.0, "probe", "ran")))
        s.load(script)
        log = s.run(0.01, record=["Ramp.out"])
    assert log["Ramp.out[0]"][-1] == pytest.approx(5.0 * 0.009)
    assert s.failures == [(0.0, "probe", "ran")]


@pytest.mark.parametrize("target, words", [
    ("Rmap.slope", "has no component 'Rmap' (did you mean: Ramp?)"),
    ("Ramp.slop", "has no property 'slop' (did you mean: slope?)"),
])
def test_an_override_of_what_does_not_exist_is_refused_before_the_run(script, target, words):
    with Session() as s:
        s.set(target, 1.0)
        s.load(script)
        with pytest.raises(DeployerError, match=words.replace("(", r"\(").replace(")", r"\)").replace("?", r"\?")):
            s.run(0.01)


def test_a_failing_scheduled_statement_is_kept_and_the_run_goes_on(script):
    with Session() as s:
        s.load(script)
        s.at(0.002, "Ramp.slope = array(0.0/0.0)")
        log = s.run(0.005, record=["Ramp.out"])
    assert len(s.failures) == 1 and "refused while Ramp runs" in s.failures[0][2]
    assert len(log) == 5


def test_bad_times_and_durations_are_refused(script):
    with Session() as s:
        s.load(script)
        for bad in (-1.0, float("nan"), float("inf")):
            with pytest.raises(DeployerError):
                s.at(bad, "Ramp.stop()")
            with pytest.raises(DeployerError):
                s.run(bad)


def test_a_wait_inside_a_block_runs_for_wait_duration(tmp_path):
    p = tmp_path / "nested.ops"
    p.write_text(SCRIPT.replace("waitForInterrupt()", "if true then { waitForInterrupt() }"))
    with Session(wait_duration=0.02, out=lambda line: None) as s:
        s.load(p)
        assert s.ran and s.engine.now() == pytest.approx(0.02) and not s.waiting


def test_installed_scripts_load_by_their_package_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)                       # not the checkout
    with Session(out=lambda line: None) as s:
        s.load("sergio/base.ops")
        assert "Safety" in s.engine.components
    with pytest.raises(DeployerError, match="sergio/bse.ops: no such script .did you mean: sergio/base.ops"):
        Session().load("sergio/bse.ops")


def test_without_pandas_to_pandas_says_what_to_install(script, monkeypatch):
    import builtins
    real_import = builtins.__import__

    def no_pandas(name, *args, **kw):
        if name == "pandas":
            raise ImportError("no pandas here")
        return real_import(name, *args, **kw)
    with Session() as s:
        s.load(script)
        log = s.run(0.002, record=["Ramp.out"])
    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(DeployerError, match="to_pandas needs pandas .* to_numpy needs nothing more"):
        log.to_pandas()
    assert log.to_numpy().shape == (2, 2)


MATRIX = """loadComponent("M", "MATH::MatrixTransform")
M.Nrows = 1
M.Ncolumns = 2
"""


def test_a_set_after_load_of_a_property_configure_makes_is_applied_at_configure():
    with Session() as s:
        s.load_text(MATRIX)
        s.set("M.function1", [2.0, 3.0])                 # M not configured: no function1 yet
        s.statement("M.configure")
        assert s.component("M").function1.tolist() == [2.0, 3.0]
        s.statement("M.function1 = array(9.0, 9.0)")     # the pin wins over the script
        assert s.component("M").function1.tolist() == [2.0, 3.0]


def test_a_refused_pin_leaves_the_old_value_and_pin():
    """A refused --set (here on a running component) must not stay pinned: the scripts'
    valid writes are then replaced by the earlier, valid pin, not by the refused value."""
    with Session() as s:
        s.load_text(MATRIX + "M.configure\nM.function1 = array(1.0, 1.0)\nM.start\n")
        s.set("M.function1", [4.0, 4.0])
        with pytest.raises(DeployerError, match="has 1 entry"):
            s.set("M.function1", [1.0])
        s.statement("M.function1 = array(5.0, 5.0)")
        assert s.component("M").function1.tolist() == [4.0, 4.0]


def test_the_summary_says_whether_a_record_replaced_a_file(script, tmp_path):
    from deployer.core.files import describe_written
    for existed in (False, True):
        path = tmp_path / "rec.csv"
        if existed:
            path.write_text("old\n")
        else:
            path.unlink(missing_ok=True)
        with Session() as s:
            s.load(script)
            s.record_to(path, ["Ramp.out"])
            s.run(duration=0.005)
            lines = describe_written(s.engine)
        line = next(x for x in lines if "rec.csv" in x)
        assert ("replaced" in line) is existed, line
