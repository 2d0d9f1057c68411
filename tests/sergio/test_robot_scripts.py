"""The compatibility corpus: SERGIO's deployments in the style of the robot's own scripts
(sergio/robot/), run as its launch file runs them, end to end.

They use what the real scripts use and our own scripts avoid: OCL's command line with the
deployer named HARDWARE, the ``os`` service shared by three ``-s`` scripts, ``ints (3)``
for one reference port of size 3, a 4-channel error filter fed three errors feeding a
Safety with ``NJ = 3``, the heartbeat on a wheel encoder, ``Signal::TraceCrash`` writing
to a folder of the robot. Each runs 5 s, tracks a reference and writes its trace.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from deployer.cli import main
from sergio.testing import Scenario

ROBOT = Path(__file__).resolve().parents[2] / "sergio" / "robot"
SOEM, BASE, TORSO = ROBOT / "soem.ops", ROBOT / "base_controller.ops", ROBOT / "torso_controller_ffw.ops"
TRACE, DRIVE_BASE, DRIVE_TORSO = ROBOT / "tracing" / "trace_always_odom.ops", ROBOT / "drive_base_test.ops", \
    ROBOT / "drive_torso_test.ops"


@pytest.fixture(scope="module")
def base_run(tmp_path_factory):
    """The launch file's base deployment plus the ROS side, 5 s, in a folder of its own."""
    folder = tmp_path_factory.mktemp("base")
    here = Path.cwd()
    import os
    os.chdir(folder)
    try:
        sc = Scenario(SOEM, BASE, TRACE, DRIVE_BASE, name="HARDWARE",
                      record=["BASE_Controller.references", "BASE_Controller.jointErrors",
                              "BASE_ErrorFilter.out", "BASE_Safety.enable"])
        rec = sc.run(5.0)
        return rec, sc.run_obj, folder
    finally:
        os.chdir(here)


def test_the_base_deploys_runs_and_tracks_its_reference(base_run):
    rec, session, _ = base_run
    assert rec.trips == [] and rec.exceptions == []
    assert session.component("Supervisor").get_body_part_state("base") == "Idle"   # after shutdown
    ref = rec["BASE_Controller.references"]
    e = rec["BASE_Controller.jointErrors"]
    moving = np.abs(ref).max(axis=1) > 0.1
    assert moving.sum() > 1000, "the test trajectory drives the base"
    # the thesis's loop tracks within a few cm/s; the robot's own settings (no low-pass:
    # it sits at Nyquist) do about as well in simulation
    assert np.nanmax(np.abs(e[moving])) < 0.1
    assert rec.enable_of("BASE_Safety")[100:].all()


def test_the_real_scripts_quirks_are_read_as_rtt_reads_them(base_run):
    rec, session, _ = base_run
    c = session.component
    assert c("BASE_Controller").refinport_sizes == [3]            # ints (3): one port of size 3
    assert c("BASE_Thermistor").orders == [2]                     # ints(2): one order-2 polynomial
    assert c("BASE_TemperatureCheck").smaller == [1]              # ints(1): "smaller than"
    said = [m for _, _, m in rec.log]
    # 3 errors into a filter of 4: the 4th reads 0, said once; its 4 outputs into NJ = 3
    assert sum("BASE_ErrorFilter: input in received 3 values where 4 are expected" in m for m in said) == 1
    assert sum("BASE_Safety: input jointErrors received 4 values where 3 are expected" in m for m in said) == 1
    assert sum("connecting BASE_Controller.jointErrors (3 elements) to BASE_ErrorFilter.in (4 elements)"
               in m for m in said) == 1
    f = rec["BASE_ErrorFilter.out"]
    assert np.all(np.isfinite(f[1:])) and np.all(f[1:, 3] == 0.0)


def test_the_heartbeat_on_a_wheel_encoder_does_not_report_a_standing_robot_as_a_bus_down(base_run):
    rec, _, _ = base_run
    assert not rec.logged("bus down")
    assert not rec.logged("heartbeat")


def test_the_trace_lands_in_the_working_folder_when_the_robots_folder_does_not_exist(base_run):
    rec, _, folder = base_run
    assert not Path("/home/amigo/ros/data").exists()
    path = folder / "sergio_crash.dat"
    assert path.exists()
    assert any("/home/amigo/ros/data/sergio_crash.dat" in m and str(path) in m for m in rec.logged("does not exist"))
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh, delimiter="\t"))
    assert rows[0] == ["Time", *[f"in{k}[{j}]" for k, n in ((1, 3), (2, 3), (3, 4)) for j in range(n)]]
    assert len(rows) == 1 + 10000
    last = np.array([[float(v) for v in r] for r in rows[-100:]])
    assert np.all(last[:, 1:] != -1.0)      # the last rows hold samples, not "no data"
    assert math.isclose(last[-1, 0] - last[-2, 0], 0.001)


def test_the_torso_deploys_initialises_and_tracks(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sc = Scenario(SOEM, TORSO, DRIVE_TORSO, name="HARDWARE",
                  record=["TORSO_Controller.jointErrors", "TORSO_Safety.enable", "TORSO_ReadEncoders.out"])
    rec = sc.run(5.0)
    assert rec.trips == [] and rec.exceptions == []
    enable = rec.enable_of("TORSO_Safety")
    assert enable[50:].all()                   # once the callipers initialised the encoders
    e = rec["TORSO_Controller.jointErrors"]
    assert np.nanmax(np.abs(e[50:])) < 0.0015  # the robot's own error limit
    assert rec.brakes_applied("TORSO_Safety")[:1].all() and not rec.brakes_applied("TORSO_Safety")[1200:].any()


def test_the_launch_files_command_line_runs_and_records_a_port_that_writes_late(tmp_path, monkeypatch):
    """``deployer HARDWARE -s soem.ops -s ...``: and --record names a port (the torso
    Safety's enable) whose part starts only at the end of the scripts."""
    monkeypatch.chdir(tmp_path)
    rc = main(["HARDWARE", "-s", str(SOEM), "-s", str(TORSO), "-s", str(DRIVE_TORSO), "-l", "Warning",
               "--duration", "1", "--record", "t.csv", "--ports",
               "TORSO_Controller.jointErrors,TORSO_Safety.enable,Soem.Slave_1003.caliphers"])
    assert rc == 0
    with open("t.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["time", "TORSO_Controller.jointErrors[0]", "TORSO_Controller.jointErrors[1]",
                       "TORSO_Safety.enable", "Soem.Slave_1003.caliphers.values[0]",
                       "Soem.Slave_1003.caliphers.values[1]"]
    assert len(rows) == 1 + 1000 and rows[-1][3] == "1.0"


def test_all_of_the_robots_scripts_in_one_deployer(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc = main(["HARDWARE", "-s", str(SOEM), "-s", str(BASE), "-s", str(TORSO), "-s", str(TRACE),
               "-s", str(DRIVE_BASE), "-s", str(DRIVE_TORSO), "--duration", "2", "-l", "Error"])
    assert rc == 0
    assert (tmp_path / "sergio_crash.dat").exists()
