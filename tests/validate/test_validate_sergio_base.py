"""`diagnose base`: hidden bus and plant effects in base logs are found, and nothing else.

The logs are simulated here (``sergio.diagnose.synthetic``: the MecanumBase plant
through the bus's actuator chain, a PI velocity loop at 1 kHz) with one hidden
effect each; the shipped log sergio/data/base_test.csv comes from the deployer.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from validate.cli import main
from sergio.diagnose.synthetic import base_log

DATA = Path(__file__).resolve().parents[2] / "sergio" / "data"
X_ONLY = ((0, 0.5), (0, -0.5))
X_AND_Y = ((0, 0.5), (1, 0.5))


def diagnose(path, tmp_path):
    out = tmp_path / (Path(path).stem + ".json")
    assert main(["base", str(path), "--json", str(out)]) == 0
    return json.loads(out.read_text())


def causes(report):
    return [f["cause"] for f in report["findings"]]


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    root = tmp_path_factory.mktemp("base")
    return {
        "offset": base_log(root / "offset.csv", X_AND_Y, {"offset_bits": [0.0, 30.0, 0.0, 0.0]}),
        "loss": base_log(root / "loss.csv", X_ONLY, {"frame_loss": 2e-3}, seed=1),
        "delay": base_log(root / "delay.csv", X_ONLY, {"extra_delay": 3}),
        "clean": base_log(root / "clean.csv", X_ONLY, {}),
    }


def test_a_hidden_actuator_offset_is_found_on_its_wheel(logs, tmp_path):
    report = diagnose(logs["offset"], tmp_path)
    assert causes(report) == ["actuator_offset"]
    found = report["findings"][0]
    assert found["channel"] == "wheel2"
    assert found["parameters"]["wheel2.offset_bits"] == pytest.approx(30.0, rel=0.15)
    assert found["gain"] > 0.5 and found["evidence"]["holdout_gain"] > 0.3
    assert report["extended_model"]["bus"]["offset_bits"]["wheel2"] == pytest.approx(14 + 30, rel=0.1)
    assert report["validation"]["gain"] > 0 and report["unexplained"] is False


def test_lost_frames_are_found_from_held_rows(logs, tmp_path):
    report = diagnose(logs["loss"], tmp_path)
    assert causes(report) == ["frame_loss"]
    found = report["findings"][0]
    assert found["channel"] == "bus"
    # bursts per observable cycle, against 2e-3 hidden and 1e-5 nominal
    assert 1e-3 < found["parameters"]["probability"] < 4e-3
    assert 1 <= found["parameters"]["mean_burst"] <= 4
    assert found["evidence"]["p_value"] < 1e-6


def test_a_longer_process_data_delay_is_found(logs, tmp_path):
    report = diagnose(logs["delay"], tmp_path)
    assert causes(report) == ["time_delay"]
    # nominal: logged at k, read at k+1, acting over a cycle, encoders 1 late: 2.5 ms; +3 cycles
    assert report["findings"][0]["parameters"]["delay"] == pytest.approx(0.0055, rel=0.15)
    assert report["extended_model"]["bus"]["extra_delay_cycles"] == pytest.approx(3.0, abs=0.5)


def test_no_finding_without_a_hidden_effect(logs, tmp_path):
    report = diagnose(logs["clean"], tmp_path)
    assert report["findings"] == []
    assert report["unexplained"] is False
    assert report["not_tried"]["frame_loss"].startswith("0 held bursts")


@pytest.mark.slow
@pytest.mark.parametrize("hidden, cause, name, value", [
    ({"drive.stiffness": 9.0}, "drive_train_compliance", "stiffness", 9.0),
    ({"kinematics.wheel_radius": 0.0775}, "wheel_radius_error", "wheel_radius", 0.0775),
])
def test_plant_differences_are_found(tmp_path, hidden, cause, name, value):
    report = diagnose(base_log(tmp_path / "log.csv", X_ONLY, hidden), tmp_path)
    assert causes(report) == [cause]
    assert report["findings"][0]["parameters"][name] == pytest.approx(value, rel=0.02)


def test_an_offset_fitted_on_one_log_validates_on_another(logs, tmp_path):
    other = base_log(tmp_path / "other.csv", ((1, -0.5), (0, -0.5)), {"offset_bits": [0.0, 30.0, 0.0, 0.0]})
    out = tmp_path / "cross.json"
    assert main(["base", str(logs["offset"]), "--validate", str(other), "--json", str(out)]) == 0
    validation = json.loads(out.read_text())["validation"]
    assert validation["source"] == "validation log" and validation["gain"] > 0.5


@pytest.mark.slow
def test_the_shipped_log_shows_its_soft_drive_trains_and_offset(tmp_path):
    report = diagnose(DATA / "base_test.csv", tmp_path)
    found = {f["cause"]: f for f in report["findings"]}
    assert set(found) == {"actuator_offset", "drive_train_compliance"}
    assert found["actuator_offset"]["parameters"]["wheel3.offset_bits"] == pytest.approx(15.0, rel=0.15)
    assert found["drive_train_compliance"]["parameters"]["stiffness"] == pytest.approx(4.56, rel=0.15)
    assert report["not_tried"]["frame_loss"].startswith("needs a log with a row every bus cycle")


def test_bad_base_logs_exit_2_naming_what_is_missing(tmp_path, capsys):
    t = np.arange(300) * 0.001
    partial = tmp_path / "partial.csv"
    header = "time," + ",".join(f"Encoders.out[{i}]" for i in range(4))
    np.savetxt(partial, np.column_stack([t, np.zeros((t.size, 4))]), delimiter=",", header=header,
               comments="")
    assert main(["base", str(partial)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("diagnose: error: ") and "Addition.out[0..3]" in err

    still = tmp_path / "still.csv"
    header += "," + ",".join(f"Addition.out[{i}]" for i in range(4))
    np.savetxt(still, np.column_stack([t, np.zeros((t.size, 8))]), delimiter=",", header=header,
               comments="")
    assert main(["base", str(still)]) == 2
    assert "too little excitation" in capsys.readouterr().err

    assert main(["base", str(still), "--columns", "speed=Encoders.vel"]) == 2
    assert "unknown signal 'speed'" in capsys.readouterr().err
