"""Real data: the screw-drive measurements, loaded in SI units and diagnosed for friction."""

from pathlib import Path

import numpy as np
import pytest

from validate.axis import diagnose_axis
from analysis.errors import InputError
from validate.model import load_model, model_from_mapping
from validate.scoring import directional
from validate.screw_drives import NOMINAL_TORQUE, RPM, main, read_epos, start_stop, steady_state

ROOT = Path(__file__).parents[2] / ".." / "shared" / "data" / "screw-drives"
NOMINAL = Path(__file__).parents[2] / "docs" / "examples" / "screw_drive_nominal.yaml"
needs_data = pytest.mark.skipif(not (ROOT / "experiments").is_dir(), reason=f"no data in {ROOT}")


@pytest.fixture(scope="module")
def reports():
    """Diagnoses of the steady-state runs of each drive against the frictionless nominal model."""
    cache = {}

    def get(drive):
        if drive not in cache:
            cache[drive] = diagnose_axis(steady_state(drive, ROOT), load_model(NOMINAL))[0]
        return cache[drive]
    return get


@needs_data
def test_hand_edited_first_rows_are_dropped():
    folder = ROOT / "experiments" / "driveNo3" / "steady_state" / "0.096kg"
    for name in ("1.csv", "2.csv", "n1.csv"):
        t, qd, u = read_epos(folder / name)
        assert t.size == 499 and t[0] > 0
        assert np.all(np.abs(u) < 0.5 * NOMINAL_TORQUE)  # no -1200 % artefact left
    t, _, _ = read_epos(folder / "10.csv")
    assert t.size == 500 and t[0] == 0.0


@needs_data
def test_units_and_signs():
    t, qd, u = read_epos(ROOT / "experiments" / "driveNo3" / "steady_state" / "0.096kg" / "100.csv")
    assert np.median(qd) == pytest.approx(100 * RPM, rel=0.05)    # negated to positive
    assert 0.05 * NOMINAL_TORQUE < np.median(u) < 0.2 * NOMINAL_TORQUE
    assert np.diff(t)[0] == pytest.approx(0.0128)


@needs_data
def test_concatenated_runs_are_separate_segments():
    data = steady_state("driveNo1", ROOT)
    assert data.q is None and data.qd.size == data.t.size == 32 * 500
    assert np.all(np.diff(data.t) > 0)
    assert data.qd[0] < 0 < data.qd[-1]                      # ordered by speed


def test_hand_edit_elsewhere_is_an_error(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("Sampling period:;1.0\nms;rpm;%\n0;1;2\n1;1;5,,was 2\n2;1;2\n")
    with pytest.raises(InputError, match="line 4: hand-edited value"):
        read_epos(path)
    path.write_text("a,b\n1,2\n")
    with pytest.raises(InputError, match="not an EPOS-Studio export"):
        read_epos(path)


@needs_data
def test_worm_drive_friction_is_direction_dependent(reports):
    report = reports("driveNo3")
    levels = directional(model_from_mapping(report["extended_model"]))
    assert levels["neg_level"] > 1.5 * levels["pos_level"] > 0
    assert report["validation"]["gain"] > 0.8
    # Coulomb friction and an offset, or per-direction friction: while moving the same
    # function, and the report says so rather than choosing
    names = {f["cause"]: f for f in report["findings"]}
    if "asymmetric_friction" not in names:
        assert "asymmetric_friction" in names["offset"]["evidence"]["not_separable_from"]


@needs_data
@pytest.mark.parametrize("drive", ["driveNo1", "driveNo2"])
def test_lead_screws_friction_is_found(reports, drive):
    report = reports(drive)
    first = report["findings"][0]
    assert first["cause"] in ("coulomb_friction", "asymmetric_friction")
    assert first["gain"] > 0.7 and report["validation"]["gain"] > 0.7
    # A model without friction leaves about all the torque unexplained.
    assert report["nominal"]["relative_error"] > 0.9


@needs_data
def test_start_stop_run_validates_the_worm_drive_model():
    report, _, _ = diagnose_axis(steady_state("driveNo3", ROOT), load_model(NOMINAL),
                                 start_stop("driveNo3", "200", ROOT))
    assert report["validation"]["source"] == "validation data"
    assert report["validation"]["gain"] > 0.8


@needs_data
def test_converter_cli(tmp_path, capsys):
    out = tmp_path / "drive3.csv"
    assert main(["driveNo3", "--root", str(ROOT), "-o", str(out)]) == 0
    header = out.read_text().splitlines()[0]
    assert header == "t,qd,u"
    assert main(["driveNo3", "--root", str(tmp_path), "-o", str(out)]) == 2
    assert "no steady-state runs" in capsys.readouterr().err
