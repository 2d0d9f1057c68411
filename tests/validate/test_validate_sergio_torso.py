"""`diagnose torso` on the shipped logs: the thesis's identified torso against the design model.

sergio/data/torso_sweep.csv was simulated with the identified torso (P = 6.5754,
4.3237, 2.47 kg m, trunk centre of mass 2 deg off, Coulomb 0.0075 / 0.0291 Nm,
trunk direction term 0.0096 Nm, legs' load-proportional friction 0.2881); the
nominal model is the design estimate (P = 6.53, 5.14, 2.35, no offset, no
friction). See sergio/data/README.md.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from validate.cli import main

DATA = Path(__file__).resolve().parents[2] / "sergio" / "data"


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("torso") / "report.json"
    status = main(["torso", str(DATA / "torso_sweep.csv"), "--validate", str(DATA / "torso_test.csv"),
                   "--json", str(out)])
    assert status == 0
    return json.loads(out.read_text())


def finding(report, joint, cause):
    found = [f for f in report["findings"] if f.get("joint") == joint and f["cause"] == cause]
    assert found, f"no {cause} on the {joint}: {[(f.get('joint'), f['cause']) for f in report['findings']]}"
    return found[0]


def test_the_gravity_error_is_found_on_both_drives(report):
    trunk = finding(report, "trunk", "gravity_error")["parameters"]
    assert trunk["P3"] == pytest.approx(2.47, rel=0.03)           # design: 2.35
    assert math.degrees(trunk["trunk_com_offset"]) == pytest.approx(2.0, abs=0.6)
    legs = finding(report, "legs", "gravity_error")["parameters"]
    assert legs["P1"] == pytest.approx(6.5754, rel=0.02)
    assert legs["P2"] == pytest.approx(4.3237, rel=0.03)          # design: 5.14


def test_direction_dependent_friction_of_the_trunk(report):
    trunk = {f["cause"]: f for f in report["findings"] if f.get("joint") == "trunk"}
    if "asymmetric_friction" not in trunk:
        # an offset is the direction term while the drive moves; the report says it cannot tell
        assert "asymmetric_friction" in trunk["actuator_offset"]["evidence"]["not_separable_from"]
    physics = report["extended_model"]["physics"]
    assert physics["identified.coulomb"][1] == pytest.approx(0.0291, rel=0.1)
    assert physics["identified.direction"][1] == pytest.approx(0.0096, rel=0.15)


def test_load_proportional_friction_of_the_legs(report):
    legs = finding(report, "legs", "load_proportional_friction")["parameters"]
    assert legs["load_friction"] == pytest.approx(0.2881, rel=0.05)
    physics = report["extended_model"]["physics"]
    assert physics["identified.proportional"] == pytest.approx([0.2881, 0.0], abs=0.015)
    assert physics["identified.coulomb"][0] == pytest.approx(0.0075, rel=0.15)


def test_the_extended_model_explains_the_other_experiment(report):
    assert report["unexplained"] is False
    assert report["nominal"]["relative_error"] > 0.3
    validation = report["validation"]
    assert validation["source"] == "validation log"
    assert validation["gain"] > 0.8
    assert validation["rms_extended"] < 0.005                     # Nm, against 0.028 nominal
    assert "frame_loss" in report["not_tried"]                    # 20 ms rows


def test_the_extended_physics_is_a_valid_simulator_override(report):
    from sergio.models.torso import Torso
    physics = report["extended_model"]["physics"]
    plant = Torso(overrides=physics)
    assert plant.P == pytest.approx([physics["identified.P1"], physics["identified.P2"],
                                     physics["identified.P3"]])
    assert report["extended_model"]["soem_physics"].startswith("[torso.model=identified, ")


def test_no_finding_against_the_model_that_made_the_data(capsys):
    assert main(["torso", str(DATA / "torso_sweep.csv"), "--model", "identified"]) == 0
    out = capsys.readouterr().out
    assert "findings: none" in out and "unexplained: no" in out


def write_log(path, t, spindles, bits):
    header = "time,Encoders.out[0],Encoders.out[1],OutputLimit.out[0],OutputLimit.out[1]"
    np.savetxt(path, np.column_stack([t, spindles, bits]), delimiter=",", header=header, comments="")
    return path


def test_bad_logs_exit_2_with_one_line(tmp_path, capsys):
    t = np.arange(500) * 0.02
    standing = write_log(tmp_path / "standing.csv", t, np.tile([0.26, 0.40], (t.size, 1)),
                         np.zeros((t.size, 2)))
    assert main(["torso", str(standing)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("diagnose: error: ") and err.count("\n") == 1
    assert "no joint can be diagnosed" in err and "too little excitation" in err

    partial = tmp_path / "partial.csv"
    partial.write_text("time,Encoders.out[0],Encoders.out[1]\n0,0.26,0.4\n0.02,0.26,0.4\n")
    assert main(["torso", str(partial)]) == 2
    err = capsys.readouterr().err
    assert "missing columns for the motor commands" in err and "OutputLimit.out[0..1]" in err

    assert main(["torso", str(standing), "--set", "identified.P9=1"]) == 2
    assert "nominal torso model" in capsys.readouterr().err
