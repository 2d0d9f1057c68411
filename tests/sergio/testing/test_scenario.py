"""sergio.testing.scenario: a script deployed, inputs fed on schedule, arrays back."""
from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

from sergio.testing import FaultSpec, Scenario, first_true, ticks
from deployer.core.msgs import Twist, Vector3
from deployer.script.errors import ScriptError

ROOT = Path(__file__).resolve().parents[3]
BASE = ROOT / "sergio" / "base.ops"


def test_a_base_run_with_inputs_faults_commands_and_watches(tmp_path):
    sc = Scenario(BASE, sets={"Log.filename": str(tmp_path / "log.csv")},
                  record=["Reference.out", "Encoders.vel", "Supervisor.ebutton_status"])
    # the scenario takes /cmd_vel over from the script's trajectory player
    sc.publish_stream("/cmd_vel", [(t, Twist(Vector3(0.3, 0.0, 0.0), Vector3())) for t in ticks(0.0, 0.3, 0.01)])
    sc.inject(FaultSpec("frame_loss", "bus", 0.1, 0.002))
    sc.dashboard(0.2, 1, 23)                  # STOP the base
    sc.at(0.25, 'Supervisor.StartBodyPart("base")')
    sc.watch("state", lambda run: run.engine.components["Supervisor"].get_body_part_state("base"))
    sc.watch("idle", lambda run: run.engine.components["Supervisor"].get_body_part_state("base") == "Idle")
    rec = sc.run(0.3)
    assert rec.t.size == 300 and rec.dt == pytest.approx(0.001)
    ref = rec["Reference.out"]
    assert ref.shape == (300, 3) and ref[150, 0] == pytest.approx(0.7 * 0.151, abs=0.002)  # ramps at max_acc
    assert rec["Encoders.vel"].shape == (300, 4)
    assert rec.columns["Encoders.vel"][0] == "Encoders.vel[0]"
    # the STOP at 0.2 s: part Idle, the Safety stopped, the boards off the next cycle
    assert first_true(rec["idle"] > 0.5, rec.t) == pytest.approx(0.2, abs=0.011)
    enable = rec.enable_of("Safety")
    k = rec.index(0.21)
    assert not enable[k] and not rec.bus.enable["Slave_1001"][k + 1]
    assert rec.safe("Safety")[k + 1] and rec.safe_state("Safety")[k + 1]
    assert enable[rec.index(0.29)]            # started again at 0.25 s
    assert rec.outputs_after_disable("Safety").max() == 0.0
    assert rec.enables == {"Safety": ["Slave_1001", "Slave_1002"]}
    assert np.flatnonzero(rec.bus.lost).tolist() == [100, 101]
    assert set(rec.bus.torques) == {"base", "torso"} and rec.bus.torques["base"].shape == (300, 4)
    assert rec.bus.drive_targets["Slave_1001"] == ["wheel1", "wheel2"]
    assert rec.trips == [] and rec.exceptions == []
    assert rec.logged("fault scheduled: frame_loss")
    assert rec.logged("no longer publishes on /cmd_vel")
    assert any("safety tripped" in line for line in rec.output)  # the script's closing print


def test_a_script_without_wait_or_bus_runs_and_scheduled_errors_are_logged(tmp_path):
    script = tmp_path / "tiny.ops"
    script.write_text(textwrap.dedent("""
        loadComponent("s", "SOURCES::ConstantSignal")
        setActivity("s", 0.002, 0, 0)
        s.vector_size = 2
        s.value = array(1.0, 2.0)
        s.configure
        s.start
    """))
    sc = Scenario(script, record=["s.out"])
    sc.at(0.004, "nosuch.start")
    rec = sc.run(0.01)
    assert rec.bus is None and rec.enables == {}
    assert rec["s.out"].shape == (5, 2) and np.all(rec["s.out"] == [1.0, 2.0])
    assert rec.logged("scheduled action at t=0.0040 s failed", "ERROR")
    with pytest.raises(Exception, match="bus trace"):
        rec.safe("Safety")


def test_a_script_error_raises(tmp_path):
    script = tmp_path / "bad.ops"
    script.write_text('loadComponent("x", "NO::SuchType")\n')
    with pytest.raises(ScriptError):
        Scenario(script).run(0.01)


def test_fault_kinds_of_the_scripts_bus():
    kinds = Scenario(BASE, sets={"Log.filename": "/dev/null"}).fault_kinds()
    assert "wheel_lifted" in kinds and "wheel1" in kinds["wheel_lifted"]
