"""Shared set-up of the safety tests: short base and torso runs on the simulated bus.

The runs are kept to a fraction of a simulated second around the fault, so the whole
directory stays fast; scripts/fault_campaign.py runs the same faults on the thesis's
test trajectories.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

if str(Path(__file__).parent) not in sys.path:
    sys.path.append(str(Path(__file__).parent))

from safety_support import SHORT_BASE  # noqa: E402


@pytest.fixture
def base_sets(tmp_path: Path) -> dict:
    """Property overrides of a short base run that logs into the test's directory."""
    return {"Trajectory.trajectory": SHORT_BASE, "Log.filename": str(tmp_path / "base_log.csv")}
