"""scripts/fault_campaign.py: the cases of each part, and a batch run that gives the
table of the runs one after the other in this process."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "fault_campaign.py"

COMMON_START = ["none (fault-free run)", "frame_loss bus 1 frame", "frame_loss bus 2 frames",
                "frame_loss bus 3 frames", "frame_loss bus 4 frames (thesis 3.6.3)", "frame_loss bus 100 ms"]


@pytest.fixture(scope="module")
def campaign() -> ModuleType:
    spec = importlib.util.spec_from_file_location("fault_campaign", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses, and pickling to the worker processes, look it up by name
    spec.loader.exec_module(module)
    return module


def test_every_fault_of_each_part_is_a_case(campaign):
    base = [c.name for c in campaign.base_cases(campaign.BASE)]
    torso = [c.name for c in campaign.torso_cases(campaign.TORSO)]
    assert base == [*COMMON_START, "encoder_freeze wheel1", "encoder_jump wheel1 1000 counts",
                    "wheel_blocked wheel1", "wheel_lifted wheel1", "wheel_lifted wheel3",
                    "motor_disconnected wheel1", "amplifier_offset wheel1 100 bits",
                    "heartbeat_loss Slave_1001", "emergency_pressed ebutton1"]
    assert torso == [*COMMON_START, "encoder_freeze legs", "encoder_freeze trunk",
                     "encoder_jump legs 1000 counts", "motor_disconnected legs", "motor_disconnected trunk",
                     "amplifier_offset trunk 100 bits", "heartbeat_loss Slave_1003",
                     "calliper_wrong legs 20 mm from t=0", "brake_released legs, loop stopped",
                     "emergency_pressed ebutton1"]
    assert all(p.exists() for part in (campaign.BASE, campaign.TORSO, *campaign.COMPARED) for p in part.paths)


@pytest.mark.slow
def test_the_batch_gives_the_table_of_the_serial_runs(campaign, tmp_path, capsys):
    """The fault-free run and one fault case on the process pool and one after the other
    in this process: the same CSV, every figure (two short base runs each way, ~15 s)."""
    pool, serial = tmp_path / "pool.csv", tmp_path / "serial.csv"
    args = ["--part", "base", "--only", "none,emergency"]
    assert campaign.main([*args, "--csv", str(pool), "--workers", "2"]) == 0
    assert campaign.main([*args, "--csv", str(serial), "--workers", "1"]) == 0
    assert pool.read_text() == serial.read_text()
    rows = pool.read_text().splitlines()[1:]
    assert [r.split(",")[0] for r in rows] == ["base: none (fault-free run)", "base: emergency_pressed ebutton1"]
    assert "all requirements met" in capsys.readouterr().out
