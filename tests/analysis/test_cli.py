"""The ``analyze`` command: outputs, files, and bad input ending with status 2 and a
message (never a traceback)."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from analysis.cli import main
from analysis_helpers import ROOT, closed_loop_runs

TS = 1e-3
P_NUM, P_DEN = scipy.signal.cont2discrete(([1.0], [0.01, 0.05, 0.0]), TS, method="zoh")[:2]
P_NUM = np.ravel(P_NUM)
C_NUM, C_DEN = scipy.signal.bilinear([0.05 * 4.0, 4.0], [1 / (2 * np.pi * 200), 1.0], fs=1 / TS)


def _write_trace(path: Path, n: int = 6000, seed: int = 0, with_time: bool = True) -> Path:
    """A trace as Signal::Tracing writes it: time, plant input, noise, error."""
    d, u, e = closed_loop_runs(P_NUM, P_DEN, C_NUM, C_DEN, n, seed=seed)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        cols = ["PlantInput.out[0]", "Noise.out[0]", "Controller.jointErrors[0]"]
        w.writerow((["time"] if with_time else []) + cols)
        for k in range(n):
            w.writerow(([repr(k * TS)] if with_time else []) + [repr(float(u[k])), repr(float(d[k])), repr(float(e[k]))])
    return path


FRF_ARGS = ["--d", "Noise.out[0]", "--u", "PlantInput.out", "--e", "Controller.jointErrors"]


def test_frf_writes_the_json_of_the_issue_and_a_table(tmp_path, capsys):
    trace = _write_trace(tmp_path / "t.csv")
    out = tmp_path / "frf.json"
    assert main(["frf", str(trace), *FRF_ARGS, "--resolution", "2", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "resolution 2 Hz (Hann window of 500 samples at 1000 Hz, 50 % overlap, 23 averages)" in text
    assert "|P11| [dB]" in text and "coherence exceeds 0.9" in text
    data = json.loads(out.read_text())
    assert {"f", "P", "S", "PS", "coherence"} <= set(data)
    nf = len(data["f"])
    assert np.array(data["P"]).shape == (1, 1, nf, 2)
    assert np.array(data["coherence"]).shape == (1, 1, nf)
    assert data["resolution"] == pytest.approx(2.0) and data["fs"] == pytest.approx(1000.0)
    p = np.array(data["P"])[0, 0, :, 0] + 1j * np.array(data["P"])[0, 0, :, 1]
    f = np.array(data["f"])
    truth = scipy.signal.freqz(P_NUM, P_DEN, worN=f, fs=1000.0)[1]
    band = (f > 20) & (f < 300)
    assert np.abs(p[band] / truth[band] - 1).max() < 0.05


def test_frf_plots_are_written(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    trace = _write_trace(tmp_path / "t.csv")
    png = tmp_path / "frf.png"
    assert main(["frf", str(trace), *FRF_ARGS, "--plot", str(png), "--title", "test", "--unit", "rad/Nm"]) == 0
    assert png.stat().st_size > 10_000
    assert (tmp_path / "frf_sensitivities.png").exists()


def test_frf_needs_fs_without_a_time_column(tmp_path, capsys):
    trace = _write_trace(tmp_path / "t.csv", with_time=False)
    assert main(["frf", str(trace), *FRF_ARGS]) == 2
    assert "no 'time' column; give the sampling rate with --fs HZ" in capsys.readouterr().err
    assert main(["frf", str(trace), *FRF_ARGS, "--fs", "1000"]) == 0


@pytest.mark.parametrize("args, message", [
    (["frf", "missing.csv", *FRF_ARGS], "missing.csv: cannot read"),
    (["frf", "{t}", "--d", "Nois.out[0]", "--u", "PlantInput.out", "--e", "Controller.jointErrors"],
     "has no column 'Nois.out[0]' (did you mean Noise.out"),
    (["frf", "{t}", "{t}", *FRF_ARGS], "--d names 1 column(s) (Noise.out[0]) for 2 traces"),
    (["frf", "{t}", "--d", "Noise.out[0]", "--u", "PlantInput.out,Noise.out", "--e", "Controller.jointErrors"],
     "1 excited input(s) but 2 plant input column(s)"),
    (["frf", "{t}", *FRF_ARGS, "--resolution", "0.01"], "measure longer or ask for a coarser --resolution"),
    (["frf", "{t}", *FRF_ARGS, "--start", "100"], "no samples between 100.0 s"),
    (["frf", "{bad}", *FRF_ARGS], "line 3: column 'a' is not a number: 'abc'"),
    (["frf", "{empty}", *FRF_ARGS], "empty file or no header row"),
    (["margins", "--frf", "{t}", "--script", "x.ops", "--controller", "C"], "not a JSON file"),
    (["rga", "--frf", "nofile.json"], "nofile.json: cannot read"),
])
def test_bad_input_exits_2_with_a_message(tmp_path, capsys, args, message):
    trace = _write_trace(tmp_path / "t.csv", n=3000)
    bad = tmp_path / "bad.csv"
    bad.write_text("time,a\n0.0,1.0\n0.001,abc\n")
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    argv = [a.format(t=trace, bad=bad, empty=empty) for a in args]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err


def test_argparse_errors_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["frf", "t.csv", "--d", "x"])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        main(["frf", "t.csv", *FRF_ARGS, "--resolution", "-3"])
    assert exc.value.code == 2
    assert "must be a positive number" in capsys.readouterr().err


def _synthetic_frf(tmp_path: Path, n: int) -> Path:
    """A diagonal, robot-space-like velocity plant 1/(m s) with a 2-sample delay, as JSON."""
    f = np.arange(0.5, 500.0, 0.5)
    z = np.exp(2j * np.pi * f * TS)
    masses = [70.0, 70.0, 7.0][:n]
    p = np.zeros((n, n, f.size), dtype=complex)
    for i, m in enumerate(masses):
        p[i, i] = TS / (m * (z - 1)) * z**-2       # ZOH of 1/(m s), two samples late
    p[0, 1 % n] += 0.01 * p[0, 0] if n > 1 else 0
    data = {"f": f.tolist(), "P": np.stack([p.real, p.imag], -1).tolist(), "fs": 1000.0, "nperseg": 2000,
            "averages": 10}
    path = tmp_path / "frf.json"
    path.write_text(json.dumps(data))
    return path


def test_margins_of_the_base_controller_on_a_mass(tmp_path, capsys):
    frf = _synthetic_frf(tmp_path, 3)
    out = tmp_path / "m.json"
    assert main(["margins", "--frf", str(frf), "--script", str(ROOT / "sergio/base.ops"),
                 "--controller", "Controller", "--names", "x,y,phi", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "zero_freq_WeakIntegrator [Hz]" in text and "MIMO criterion" in text
    data = json.loads(out.read_text())
    assert data["directions"] == ["x", "y", "phi"]
    # on a pure 70 kg mass the table 2.1 x-loop crosses near 3.5 Hz with little phase margin
    # (docs/sergio-models.md: the real plant's compliance is what gives it its 40 deg)
    assert 3.0 < data["margins"]["x"]["bandwidth"] < 4.0
    assert data["margins"]["x"]["phase_margin"] < 15
    assert data["mimo"]["satisfied"] is True


def test_margins_hints_at_the_transformations(tmp_path, capsys):
    frf = _synthetic_frf(tmp_path, 1)
    assert main(["margins", "--frf", str(frf), "--script", str(ROOT / "sergio/base.ops"),
                 "--controller", "Controller"]) == 2
    err = capsys.readouterr().err
    assert "has 1 directions, Controller controls 3: choose them with --elements" in err
    assert "--output-transform WheelsToRobot --input-transform RobotToWheels" in err
    assert main(["margins", "--frf", str(frf), "--script", str(ROOT / "sergio/base.ops"),
                 "--controller", "Controller", "--elements", "1"]) == 0
    assert main(["margins", "--frf", str(frf), "--script", str(ROOT / "sergio/base.ops"),
                 "--controller", "Controller", "--elements", "7"]) == 2
    assert "[7] outside 1..3" in capsys.readouterr().err
    assert main(["margins", "--frf", str(frf), "--script", str(ROOT / "sergio/base.ops"),
                 "--controller", "Safety"]) == 2
    assert "is a SUPERVISORY::Safety, not a FILTERS::Controller" in capsys.readouterr().err


def test_rga_of_a_square_frf_and_transform_errors(tmp_path, capsys):
    frf = _synthetic_frf(tmp_path, 3)
    out = tmp_path / "rga.json"
    assert main(["rga", "--frf", str(frf), "--json", str(out), "--at", "1,10,100"]) == 0
    data = json.loads(out.read_text())
    assert np.allclose(data["rga_number"], 0.0, atol=1e-12)      # a triangular plant: RGA = I
    assert main(["rga", "--frf", str(frf), "--output-transform", "WheelsToRobot"]) == 2
    assert "give it with --script" in capsys.readouterr().err
    assert main(["rga", "--frf", str(frf), "--script", str(ROOT / "sergio/base.ops"),
                 "--output-transform", "WheelsToRobot"]) == 2
    assert "output transformation is 3 x 4, the plant has 3 outputs" in capsys.readouterr().err


def test_plot_without_matplotlib_says_how_to_get_it(tmp_path, capsys, monkeypatch):
    trace = _write_trace(tmp_path / "t.csv", n=3000)
    monkeypatch.setitem(__import__("sys").modules, "matplotlib", None)   # import fails
    assert main(["frf", str(trace), *FRF_ARGS, "--plot", str(tmp_path / "x.png")]) == 2
    assert "pip install 'sergio-deployer[plot]'" in capsys.readouterr().err
