"""analyze measure: a measurement script run once per value of a variable as a batch,
the traces collected from the runs' own directories."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sergio
from analysis.cli import main
from analysis.measure import locate
from analysis_helpers import ROOT, run_deployer

AIR = str(ROOT / "sergio" / "frf_base_air.ops")


def _noisy_wheels(trace: Path) -> list[int]:
    header = trace.read_text().split("\n", 1)[0].split(",")
    data = np.loadtxt(trace, delimiter=",", skiprows=1)
    return [i + 1 for i in range(4) if np.abs(data[:, header.index(f"Noise.out[{i}]")]).max() > 0]


def test_each_run_gets_its_value_and_writes_what_the_deployer_writes(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["measure", AIR, "--each", "FRF_WHEEL=1,3", "--duration", "0.2", "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(" (")[0] for line in lines] == [f"FRF_WHEEL=1: {out / 'frf_base_air_wheel1.csv'}",
                                                       f"FRF_WHEEL=3: {out / 'frf_base_air_wheel3.csv'}"]
    assert sorted(p.name for p in out.iterdir()) == ["frf_base_air_wheel1.csv", "frf_base_air_wheel3.csv"]
    assert _noisy_wheels(out / "frf_base_air_wheel1.csv") == [1]
    assert _noisy_wheels(out / "frf_base_air_wheel3.csv") == [3]
    direct = run_deployer("sergio/frf_base_air.ops", 0.2, tmp_path / "frf_base_air_wheel3.csv", {"FRF_WHEEL": "3"})
    assert direct.read_bytes() == (out / "frf_base_air_wheel3.csv").read_bytes()


def test_runs_writing_the_same_file_are_an_error_and_nothing_is_written(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["measure", AIR, "--each", "UNUSED=1,2", "--duration", "0.05", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "UNUSED=1 and UNUSED=2 both wrote frf_base_air_wheel1.csv" in err and "nothing written" in err
    assert not out.exists()


def test_a_failing_run_is_named(tmp_path, capsys):
    assert main(["measure", AIR, "--each", "FRF_WHEEL=2", "--set", "nonsense", "--workers", "1",
                 "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "items[0] (FRF_WHEEL=2) failed: RuntimeError: deployer frf_base_air.ops exited with status 2" in err
    assert "expected Comp.prop=VALUE" in err


@pytest.mark.parametrize("args, message", [
    (["measure", AIR, "--each", "FRF_WHEEL"], "--each 'FRF_WHEEL': expected VAR=V1,V2,..."),
    (["measure", AIR, "--each", "FRF_WHEEL="], "--each 'FRF_WHEEL=': expected VAR=V1,V2,..."),
    (["measure", "missing.ops", "--each", "A=1"], "missing.ops: no such script"),
])
def test_bad_input_ends_with_a_message(args, message, capsys):
    assert main(args) == 2
    assert message in capsys.readouterr().err


def test_a_worker_without_the_callers_path_finds_the_script_in_its_own_package():
    assert locate("/nowhere/sergio/frf_base_air.ops") == Path(sergio.__file__).parent / "frf_base_air.ops"
    with pytest.raises(FileNotFoundError, match="/nowhere/sergio/none.ops: no such script on "):
        locate("/nowhere/sergio/none.ops")
