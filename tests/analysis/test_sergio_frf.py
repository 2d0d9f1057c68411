"""The FRF scripts on the simulated robot, cross-checked against the simulator's own
linearised plant (the issue's cross-checks).

The linearised plant the loop sees, wheel torque [Nm] to wheel angle [rad], is
``MecanumBase.linear_model()`` (motor torque to motor angle, Coulomb friction left out)
behind a zero-order hold at 1 kHz, scaled by the gearbox twice (the torque goes in
through it, the encoder angle comes out through it: 1/n^2), and two samples late: the
bus delivers in cycle k the encoders sampled in cycle k-1 (``delay_sensors: 1``), and a
command computed in tick k is read by the master in tick k+1 and acts at once
(``delay_commands: 0``). The DAC and encoder quantisation and the current-sense noise
are what limits the coherence; the bits conversion itself is exact.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from analysis.cli import main
from analysis.frf import FRF
from analysis.identify import fit_two_mass
from analysis.lti import sampled_response
from analysis.loops import differentiator, siso_margins
from analysis.rga import rga_number, transform
from analysis.script import controller_model, deploy, matrix
from analysis_helpers import ROOT
from sergio.models.base import MecanumBase

TS = 1e-3
DELAY = 2        # samples: one of the bus (sensors), one of the schedule (commands)


def linearised(config: str, f: np.ndarray) -> np.ndarray:
    """The simulator's plant, wheel torques to wheel angles, as the sampled loop sees it."""
    plant = MecanumBase(overrides={"config": config})
    a, b, c = plant.linear_model()
    return sampled_response(a, b, c, TS, f, DELAY) / plant.n ** 2


def _frf(traces, tmp_path, d: str, u: str, e: str, resolution: float, name: str) -> FRF:
    out = tmp_path / f"{name}.json"
    assert main(["frf", *map(str, traces), "--d", d, "--u", u, "--e", e, "--start", "1",
                 "--resolution", str(resolution), "--json", str(out)]) == 0
    return FRF.load(out)


def _good(frf: FRF, i: int, j: int) -> np.ndarray:
    """Where the coherence of PS (and, on the diagonal, of S) exceeds 0.9: both enter P."""
    ok = frf.coherence[i, j] > 0.9
    if i == j:
        ok &= frf.coherence_S[i, j] > 0.9
    return ok


def _errors(measured: np.ndarray, model: np.ndarray, ok: np.ndarray) -> tuple[float, float]:
    ratio = measured[ok] / model[ok]
    return float(np.abs(20 * np.log10(np.abs(ratio))).max()), float(np.abs(np.angle(ratio, deg=True)).max())


def test_air_frf_matches_the_linearised_plant(air_trace, tmp_path, capsys):
    """Thesis 2.3.2 on the simulator: wheel 1 in the air, within 1 dB and 5 deg wherever
    the coherence exceeds 0.9 (4 Hz resolution: 63 averages of the 8 s used)."""
    frf = _frf([air_trace], tmp_path, "Noise.out[0]", "PlantInput.out[0]", "Controller.jointErrors[0]",
               4.0, "air")
    model = linearised("air", frf.f)[0, 0]
    ok = _good(frf, 0, 0)
    assert frf.f[ok].min() <= 15.0 and frf.f[ok].max() >= 100.0     # a wide coherent band
    db, deg = _errors(frf.P[0, 0], model, ok)
    assert db < 1.0 and deg < 5.0, (db, deg)


def test_air_frf_shows_the_drive_train_compliance_near_8_hz(air_trace, tmp_path, capsys):
    """The collocated air FRF's anti-resonance, the compliance of thesis 2.3.2 (8 Hz),
    and its resonance (13.6 Hz in the model), from a two-mass fit at 1 Hz resolution."""
    frf = _frf([air_trace], tmp_path, "Noise.out[0]", "PlantInput.out[0]", "Controller.jointErrors[0]",
               1.0, "air_fine")
    coh = np.minimum(frf.coherence[0, 0], frf.coherence_S[0, 0])
    fit = fit_two_mass(frf.f, frf.P[0, 0], TS, np.where(coh > 0.8, coh, 0.0))
    assert fit.delay == DELAY
    assert fit.antiresonance == pytest.approx(8.0, abs=0.5)
    assert fit.resonance == pytest.approx(13.6, abs=1.0)
    # the mass lines either side of it: motor + wheel below, the motor alone above
    plant = MecanumBase(overrides={"config": "air"})
    assert fit.j_a == pytest.approx(plant.n ** 2 * plant.J_m, rel=0.05)
    assert fit.j_a + fit.j_b == pytest.approx(plant.n ** 2 * plant.J_m + plant.J_w, rel=0.05)


def test_air_script_excites_only_the_chosen_wheel(air_trace):
    header = air_trace.read_text().split("\n", 1)[0].split(",")
    assert header[:2] == ["time", "PlantInput.out[0]"]
    data = np.loadtxt(air_trace, delimiter=",", skiprows=1)
    noise = data[:, [header.index(f"Noise.out[{i}]") for i in range(4)]]
    assert np.abs(noise[:, 0]).max() == pytest.approx(0.5, abs=0.01)    # +-0.5 Nm in the air
    assert np.all(noise[:, 1:] == 0.0)


# -- the floor (four runs: slow) -------------------------------------------------------------
@pytest.mark.slow
def test_floor_mimo_frf_matches_the_linearised_plant(floor_traces, tmp_path, capsys):
    """Thesis 2.3.3 on the simulator, one wheel excited per run: the diagonal within 1 dB
    and 5 deg where the coherence exceeds 0.9; the off-diagonal terms, as on the robot,
    have too little coherence to say anything (the platform's mass filters them)."""
    frf = _frf(floor_traces, tmp_path, "Noise.out", "PlantInput.out", "Controller.jointErrors", 2.0, "floor")
    assert frf.P.shape[:2] == (4, 4)
    model = linearised("floor", frf.f)
    for i in range(4):
        ok = _good(frf, i, i)
        assert frf.f[ok].min() <= 10.0 and frf.f[ok].max() >= 150.0
        db, deg = _errors(frf.P[i, i], model[i, i], ok)
        assert db < 1.0 and deg < 5.0, (i, db, deg)
    off = [frf.coherence[i, j][frf.f > 20] for i in range(4) for j in range(4) if i != j]
    assert np.mean([np.mean(c > 0.9) for c in off]) < 0.01


@pytest.mark.slow
def test_floor_rga_large_in_wheel_space_small_in_robot_space(floor_traces, tmp_path, capsys):
    """Thesis 2.4.1 / figure 2.9: below 10 Hz the wheel-space RGA number is large, the
    robot-space one (T_Rw^+ P T_tau,Rw, from base.ops's own matrices) stays near 0."""
    frf = _frf(floor_traces, tmp_path, "Noise.out", "PlantInput.out", "Controller.jointErrors", 1.0, "floor1")
    comps = deploy(ROOT / "sergio" / "base.ops")
    left, right = matrix(comps["WheelsToRobot"]), matrix(comps["RobotToWheels"])
    wheel, robot = rga_number(frf.P), rga_number(transform(frf.P, left, right))
    low = (frf.f >= 1.0) & (frf.f <= 3.0)
    assert wheel[low].min() > 1.0
    mid = (frf.f >= 4.0) & (frf.f <= 100.0)
    assert robot[mid].max() < 0.1
    assert np.median(robot[mid]) < 0.01
    # the model agrees: its wheel-space RGA number is large at low frequencies too
    model = linearised("floor", frf.f)
    assert rga_number(model)[low].min() > 1.0
    out = tmp_path / "rga.json"
    assert main(["rga", "--frf", str(tmp_path / "floor1.json"), "--script", str(ROOT / "sergio/base.ops"),
                 "--output-transform", "WheelsToRobot", "--input-transform", "RobotToWheels",
                 "--json", str(out)]) == 0
    assert np.allclose(json.loads(out.read_text())["rga_number_transformed"], robot, equal_nan=True)


@pytest.mark.slow
def test_floor_margins_of_table_2_1_match_the_linearised_plant(floor_traces, tmp_path, capsys):
    """The base controller of base.ops on the measured robot-space velocity plant against
    the same computation on the linearised plant: the loop's margins agree."""
    frf = _frf(floor_traces, tmp_path, "Noise.out", "PlantInput.out", "Controller.jointErrors", 1.0, "floor1")
    comps = deploy(ROOT / "sergio" / "base.ops")
    left, right = matrix(comps["WheelsToRobot"]), matrix(comps["RobotToWheels"])
    ctrl = controller_model(comps["Controller"])
    band = (frf.f >= 4.0) & (frf.f < 499.0)        # where the FRF is coherent
    f = frf.f[band]
    deriv = differentiator(f, TS)
    measured = transform(frf.P[..., band], left, right) * deriv
    model = transform(linearised("floor", f), left, right) * deriv
    c = ctrl.response(f)
    for i in range(3):
        m = siso_margins(f, measured[i, i] * c[i])
        ref = siso_margins(f, model[i, i] * c[i])
        assert m.crossovers[-1] == pytest.approx(ref.crossovers[-1], rel=0.05)
        assert m.phase_margin == pytest.approx(ref.phase_margin, abs=3.0)
        assert m.modulus_margin_db == pytest.approx(ref.modulus_margin_db, abs=0.5)
    out = tmp_path / "margins.json"
    assert main(["margins", "--frf", str(tmp_path / "floor1.json"), "--script", str(ROOT / "sergio/base.ops"),
                 "--controller", "Controller", "--output-transform", "WheelsToRobot",
                 "--input-transform", "RobotToWheels", "--differentiate", "--names", "x,y,phi",
                 "--fmin", "4", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["mimo"]["satisfied"] is True
    assert data["margins"]["phi"]["phase_margin"] > 20


# -- the torso -------------------------------------------------------------------------------
def test_torso_trunk_frf_shows_the_identified_inertia(torso_trunk_trace, tmp_path, capsys):
    """Thesis 3.6.1's measurement on the simulated trunk (noise and a 0.1 Hz sine about
    the middle of the screw): above the friction-dominated low frequencies the plant is
    the mass line of the identified K_a = 0.15 Nm per m/s^2 of lead screw, from the
    amplifier voltage (0.292 Nm of motor torque per volt: 10 A/V, 0.0292 Nm/A)."""
    out = tmp_path / "trunk.json"
    assert main(["frf", str(torso_trunk_trace), "--d", "Noise.out[1]", "--u", "PlantInput.out[1]",
                 "--e", "Controller.jointErrors[1]", "--start", "3.5", "--resolution", "2",
                 "--json", str(out)]) == 0
    frf = FRF.load(out)
    z = np.exp(2j * np.pi * frf.f * TS)
    hold = TS**2 * (z + 1) / (2 * (z - 1) ** 2)          # 1/s^2 behind the hold
    mass_line = 0.292 / 0.15 * np.abs(hold)
    ok = (frf.coherence[0, 0] > 0.85) & (frf.coherence_S[0, 0] > 0.85) & (frf.f >= 10) & (frf.f <= 100)
    assert ok.sum() >= 15
    # friction makes this FRF noisier than the base's: judge the mass line as a whole
    k_a = 0.15 * mass_line[ok] / np.abs(frf.P[0, 0][ok])
    assert np.median(k_a) == pytest.approx(0.15, rel=0.1)
    assert np.percentile(np.abs(20 * np.log10(k_a / 0.15)), 90) < 1.5
    assert "nan" not in torso_trunk_trace.read_text().lower()
    # the thesis controller on it (torso.ops's, read from the script)
    m_out = tmp_path / "m.json"
    assert main(["margins", "--frf", str(out), "--script", str(ROOT / "sergio/frf_torso.ops"),
                 "--controller", "Controller", "--elements", "2", "--fmin", "3", "--json", str(m_out)]) == 0
    trunk = json.loads(m_out.read_text())["margins"]["2"]
    assert 3.0 < trunk["bandwidth"] < 7.0 and trunk["phase_margin"] > 15
