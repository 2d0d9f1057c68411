"""Reading a deployment script's controller and matrices without running it."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from analysis.errors import AnalysisError
from analysis.script import controller_model, deploy, find, matrix, neighbours
from blocks.filters.controller import Controller
from deployer.testing import Harness
from sergio.models.base import kinematic_matrix, torque_matrix

ROOT = Path(__file__).resolve().parents[2]
BASE = ROOT / "sergio" / "base.ops"


@pytest.fixture(scope="module")
def base() -> dict:
    return deploy(BASE)


def test_the_controller_is_read_as_the_script_configures_it(base):
    ctrl = controller_model(find(base, "Controller", "FILTERS::Controller"))
    assert ctrl.sampling_time == pytest.approx(1e-3)
    assert ctrl.gains.tolist() == [180.0, 180.0, 80.0]
    assert [s[0] for s in ctrl.stages] == ["WeakIntegrator", "LowPass"]
    assert ctrl.settings["zero_freq_WeakIntegrator"].tolist() == [30.0, 30.0, 7.0]


def test_the_model_is_what_the_component_computes(base):
    """The running FILTERS::Controller, fed noise, against the model's transfer function."""
    snap = find(base, "Controller", "FILTERS::Controller")
    ctrl = controller_model(snap)
    props = {k: snap.properties[k] for k in ("vector_size", "sampling_time", "number_of_refports",
                                             "refinport_sizes", "number_of_ffwports", "controllers",
                                             "gains", "zero_freq_WeakIntegrator", "pole_freq_LowPass",
                                             "pole_damp_LowPass")}
    h = Harness(Controller, props)
    rng = np.random.default_rng(3)
    err = rng.normal(size=(300, 3))
    out = []
    for e in err:
        h.feed("enable", True)
        h.feed("ref_in1", e)
        h.feed("pos_in", np.zeros(3))
        h.step()
        out.append(h.output("out"))
    out = np.array(out)
    for i in range(3):
        b, a = np.array([ctrl.gains[i]]), np.array([1.0])
        for _, sb, sa in ctrl.stages:
            b, a = np.convolve(b, sb[i]), np.convolve(a, sa[i])
        assert np.allclose(out[:, i], scipy.signal.lfilter(b, a, err[:, i]), rtol=1e-9, atol=1e-9)
        # and the frequency response is that transfer function's
        f = np.array([1.0, 30.0, 200.0])
        assert np.allclose(ctrl.response(f)[i], scipy.signal.freqz(b, a, worN=f, fs=1000.0)[1])


def test_command_line_overrides_reach_the_model():
    comps = deploy(BASE, ["Controller.gains=[150, 150, 60]"])
    assert controller_model(comps["Controller"]).gains.tolist() == [150.0, 150.0, 60.0]


def test_the_transforms_are_the_thesis_kinematics(base):
    r, l = 0.075 * 1.0147, 0.540
    assert np.allclose(matrix(base["WheelsToRobot"]), np.linalg.pinv(kinematic_matrix(r, l)))
    assert np.allclose(matrix(base["RobotToWheels"]), torque_matrix(r, l))
    # the wiring is recorded, and gives the hint for a wheel-space FRF
    assert base["Controller"].inputs_from["pos_in"] == ["WheelsToRobot.out"]
    assert neighbours(base, "Controller") == "--output-transform WheelsToRobot --input-transform RobotToWheels"


def test_names_and_types_are_checked(base):
    with pytest.raises(AnalysisError, match=r"no component 'Controler' \(did you mean Controller"):
        find(base, "Controler", "FILTERS::Controller")
    with pytest.raises(AnalysisError, match="component Safety is a SUPERVISORY::Safety, not a FILTERS::Controller"):
        find(base, "Safety", "FILTERS::Controller")


def test_script_errors_are_analysis_errors(tmp_path):
    with pytest.raises(AnalysisError, match="no such script"):
        deploy(tmp_path / "missing.ops")
    bad = tmp_path / "bad.ops"
    bad.write_text('loadComponent("A", "MATH::Gain")\nA.vectorsize = "x"\n')
    with pytest.raises(AnalysisError, match=r"the script failed: .*bad.ops:2"):
        deploy(bad)
    with pytest.raises(AnalysisError, match="--set"):
        deploy(bad, ["nonsense"])


def test_deploying_leaves_no_files_behind(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    deploy(BASE)
    assert list(tmp_path.iterdir()) == []        # base.ops's Log would write base_log.csv
