"""Fixtures of the analysis tests: FRF measurements on the simulated robot, one
deployer run each, shared by the tests of a session."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from analysis_helpers import run_deployer  # noqa: E402


@pytest.fixture(scope="session")
def air_trace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Wheel 1 in the air, 9 s (8 s used): the thesis 2.3.2 measurement, shortened."""
    d = tmp_path_factory.mktemp("air")
    return run_deployer("sergio/frf_base_air.ops", 9.0, d / "air_wheel1.csv", {"FRF_WHEEL": "1"})


@pytest.fixture(scope="session")
def floor_traces(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    """The four floor runs (thesis 2.3.3), 11 s each. The wheels turn at 3 rad/s instead
    of the thesis's 1 rad/s: at 1 rad/s the noise reverses the wheels' Coulomb friction
    now and then, which the linearised plant leaves out (docs/analysis.md)."""
    d = tmp_path_factory.mktemp("floor")
    return [run_deployer("sergio/frf_base_floor.ops", 11.0, d / f"floor_wheel{w}.csv", {"FRF_WHEEL": str(w)},
                         ("Reference.maxVelocity=[3, 3, 3, 3]",))
            for w in (1, 2, 3, 4)]


@pytest.fixture(scope="session")
def torso_trunk_trace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The trunk of the torso, 8 s: after 1.5 s at rest it reaches the middle of its
    range within ~1.2 s (the legs have 6.6 cm to go: 6 s)."""
    d = tmp_path_factory.mktemp("torso")
    return run_deployer("sergio/frf_torso.ops", 8.0, d / "torso_trunk.csv", {"FRF_JOINT": "trunk"})
