"""The `diagnose` command line: JSON schema, exit codes and one-line errors on bad input."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from dataclasses import replace

from validate.causes import BY_NAME
from validate.cli import build_parser, main, modes
from validate.data import write_axis_csv
from validate.closed_loop import simulate
from validate.family import TUNING, draw_case

REPO = Path(__file__).resolve().parents[2]


FAMILY = replace(TUNING, duration=(10.0, 10.0), magnitude=(0.2, 0.4))


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A closed-loop log with hidden Coulomb friction and a gravity error, its nominal model."""
    root = tmp_path_factory.mktemp("cli")
    case = draw_case(FAMILY, 5, ("coulomb_friction", "gravity_error"))
    data = case.data
    write_axis_csv(root / "data.csv", {"time": data.t, "pos": data.q, "force": data.u})
    again = simulate(case.truth, *case.setup, seed=99).data       # the same axis, other noise
    write_axis_csv(root / "other.csv", {"time": again.t, "pos": again.q, "force": again.u})
    # the command line takes the effort for a held command (--effort command) and adds its
    # half sample itself: the family's nominal model has it in its delay
    user = replace(case.nominal, delay=case.nominal.delay - 0.5 / case.meta["rate"])
    nominal = user.to_mapping(keep=frozenset({"coulomb"}))
    (root / "model.yaml").write_text(yaml.safe_dump(nominal))
    return root, case


def run(argv):
    return main([str(a) for a in argv])


def test_json_report_schema(files, capsys):
    root, case = files
    status = run(["axis", root / "data.csv", "--model", root / "model.yaml",
                  "--columns", "t=time,q=pos,u=force", "--json", root / "report.json"])
    assert status == 0
    out = capsys.readouterr().out
    assert "findings (in the order found" in out and "coulomb_friction" in out
    report = json.loads((root / "report.json").read_text())
    assert {"nominal", "findings", "extended_model", "validation", "unexplained"} <= set(report)
    assert set(report["nominal"]) == {"rms", "relative_error"}
    assert {"samples", "fit_samples", "holdout_samples", "segments", "savgol_windows", "noise_rms",
            "conditioning"} <= set(report["data"])
    assert report["nominal"]["rms"] > 0
    assert [f["cause"] for f in report["findings"]] and all(
        f["cause"] in BY_NAME for f in report["findings"])
    for f in report["findings"]:
        assert {"cause", "parameters", "rms_after", "gain", "evidence", "uncertainty", "ci95"} <= set(f)
        assert set(f["parameters"]) == set(BY_NAME[f["cause"]].reports) == set(f["uncertainty"])
        assert isinstance(f["evidence"]["signature"], str)
        assert isinstance(f["evidence"]["not_separable_from"], list)
    assert {f["cause"] for f in report["findings"]} == {"coulomb_friction", "gravity_error"}
    first = report["findings"][0]
    assert first["gain"] == pytest.approx(1 - first["rms_after"] / report["nominal"]["rms"])
    ext = report["extended_model"]
    assert ext["coulomb"] == pytest.approx(case.truth.coulomb, rel=0.05)
    assert "+-" in out and "conditioning:" in out
    assert set(ext["gravity"]) == {"amplitude", "phase"}
    assert {"rms_nominal", "rms_extended", "gain"} <= set(report["validation"])
    assert report["validation"]["gain"] > 0.5
    assert report["unexplained"] is False


def test_extended_model_is_a_valid_model_file(files, capsys):
    root, _ = files
    run(["axis", root / "data.csv", "--model", root / "model.yaml",
         "--columns", "t=time,q=pos,u=force", "--json", root / "r.json"])
    extended = json.loads((root / "r.json").read_text())["extended_model"]
    (root / "extended.yaml").write_text(yaml.safe_dump(extended))
    assert run(["axis", root / "data.csv", "--model", root / "extended.yaml",
                "--columns", "t=time,q=pos,u=force", "--json", root / "again.json"]) == 0
    assert json.loads((root / "again.json").read_text())["findings"] == []


def test_validate_file_is_used(files, capsys):
    root, _ = files
    assert run(["axis", root / "data.csv", "--model", root / "model.yaml", "--validate",
                root / "other.csv", "--columns", "t=time,q=pos,u=force", "--json",
                root / "v.json"]) == 0
    validation = json.loads((root / "v.json").read_text())["validation"]
    assert validation["source"] == "validation data" and validation["gain"] > 0.5


def test_plot(files, capsys):
    pytest.importorskip("matplotlib")
    root, _ = files
    png = root / "report.png"
    assert run(["axis", root / "data.csv", "--model", root / "model.yaml",
                "--columns", "t=time,q=pos,u=force", "--plot", png]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_without_matplotlib_is_a_clear_error(files, capsys, monkeypatch):
    root, _ = files
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # makes `import matplotlib` fail
    status = run(["axis", root / "data.csv", "--model", root / "model.yaml",
                  "--columns", "t=time,q=pos,u=force", "--plot", root / "none.png"])
    assert status == 2
    err = capsys.readouterr().err
    assert "need matplotlib" in err and "pip install" in err


def bad_files(root: Path) -> dict[str, Path]:
    t = np.arange(0, 10, 0.01)
    paths = {}
    paths["nan"] = root / "nan.csv"
    paths["nan"].write_text("t,q,u\n0,0,0\n0.01,nan,0\n")
    paths["backwards"] = root / "backwards.csv"
    paths["backwards"].write_text("t,q,u\n0,0,0\n0.02,0,0\n0.01,0,0\n")
    paths["one_way"] = root / "one_way.csv"
    write_axis_csv(paths["one_way"], {"t": t, "q": 0.5 * t, "u": np.zeros_like(t)})
    paths["still"] = root / "still.csv"
    write_axis_csv(paths["still"], {"t": t, "q": np.zeros_like(t), "u": np.zeros_like(t)})
    paths["bad_yaml"] = root / "bad.yaml"
    paths["bad_yaml"].write_text("inertia: [1,\n")
    paths["bad_term"] = root / "term.yaml"
    paths["bad_term"].write_text("frictoin: 1\n")
    return paths


@pytest.mark.parametrize("case, message", [
    ("missing_column", "no column 'effort' for u (actuator effort); columns are: time, pos, force"),
    ("nan", "line 3: column 'q' (q) is not a finite number (empty or nan)"),
    ("backwards", "line 4: time column 't' is not increasing"),
    ("one_way", "too little excitation: only 0.0 % of the moving samples have negative velocity"),
    ("still", "too little excitation: the axis moves in only 0 of"),
    ("unreadable", "cannot read"),
    ("bad_yaml", "bad YAML at line"),
    ("bad_term", "unknown model term 'frictoin'"),
    ("bad_columns", "--columns: unknown logical name 'v'"),
    ("no_q_for_gravity", "the model has position-dependent terms"),
])
def test_bad_input_exits_2_with_one_line(files, tmp_path, capsys, case, message):
    root, _ = files
    paths = bad_files(tmp_path)
    data, model, extra = root / "data.csv", root / "model.yaml", []
    columns = ["--columns", "t=time,q=pos,u=force"]
    if case == "missing_column":
        columns = ["--columns", "t=time,q=pos,u=effort"]
    elif case in ("nan", "backwards", "one_way", "still"):
        data, columns = paths[case], []
    elif case == "unreadable":
        data = tmp_path / "absent.csv"
    elif case in ("bad_yaml", "bad_term"):
        model = paths[case]
    elif case == "bad_columns":
        columns = ["--columns", "t=time,v=pos"]
    elif case == "no_q_for_gravity":
        t = np.arange(0, 10, 0.01)
        data = tmp_path / "velocity.csv"
        write_axis_csv(data, {"t": t, "qd": np.sin(t), "u": np.zeros_like(t)})
        columns = []
    status = run(["axis", data, "--model", model, *columns, *extra])
    err = capsys.readouterr().err
    assert status == 2
    assert err.startswith("diagnose: error: ") and message in err, err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_subprocess_console_entry_no_traceback(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "validate.cli", "axis", str(tmp_path / "none.csv"),
         "--model", str(tmp_path / "none.yaml")],
        capture_output=True, text=True, cwd=REPO, timeout=60,
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert result.stderr.startswith("diagnose: error: ")


def test_modes_come_from_the_entry_point_group():
    # axis is validate's own; torso and base are SERGIO's, registered by sergio/diagnose
    assert list(modes())[:1] == ["axis"] and {"torso", "base"} <= set(modes())
    parser = build_parser()
    with pytest.raises(SystemExit) as info:
        parser.parse_args([])
    assert info.value.code == 2
    args = parser.parse_args(["axis", "d.csv", "--model", "m.yaml"])
    assert args.command == "axis" and callable(args.run)
