"""``benchmarks/golden.py compare``: bit for bit on one machine; across machines the
numbers within a tolerance and the discrete values exactly. Not timed, and no recording
(a run takes ~20 s): two small hand-made runs."""
import math

import numpy as np
import pytest

import golden

HEADER = "time,Soem.Slave_1001.encoder1.value,Safety.enable,RobotToWheels.out[0],Controller.jointErrors[0]"
REPORT = ("SERGIO base: velocity error over the test (thesis eq. 2.16), 3 samples\n"
          "  x [m/s]     0.776576    0.0266663\n  safety tripped: false; log written to base_log.csv\n"
          "exit status 0\n")


def _rows():
    t = np.arange(3) * 0.001
    return np.column_stack([t, [1000.0, 1003.0, 1007.0], [0.0, 1.0, 1.0], [0.0, -0.6813476888113997, 9.46877],
                            [math.nan, 0.25, -1e-3]])


def _write(d, rows, report=REPORT, cpu="AMD EPYC", hashes=("0.099 aa", "0.199 bb")):
    d.mkdir()
    for name in ("rec.csv", "base_log.csv"):
        lines = [",".join(repr(float(v)) for v in row) for row in rows]
        (d / name).write_text("\n".join([HEADER, *lines]) + "\n")
    (d / "stdout.txt").write_text(report)
    (d / "state.txt").write_text("\n".join(hashes) + "\n")
    (d / golden.MACHINE).write_text(f"cpu: {cpu}\nnumpy: {np.__version__}\n")
    return d


def _compare(capsys, a, b, *flags):
    code = golden.main(["compare", str(a), str(b), *flags])
    return code, capsys.readouterr().out


def test_on_one_machine_one_last_bit_differs(tmp_path, capsys):
    a = _write(tmp_path / "a", _rows())
    assert _compare(capsys, a, _write(tmp_path / "same", _rows())) == (0, "identical\n")
    rows = _rows()
    rows[1, 3] = np.nextafter(rows[1, 3], 0.0)
    code, out = _compare(capsys, a, _write(tmp_path / "b", rows))
    assert (code, out) == (1, "differ: rec.csv, base_log.csv\n")


def test_across_machines_a_last_bit_is_the_same_run(tmp_path, capsys):
    a = _write(tmp_path / "a", _rows())
    rows = _rows()
    rows[1, 3] = np.nextafter(rows[1, 3], 0.0)
    rows[2, 4] *= 1 + 1e-15
    report = REPORT.replace("0.776576", "0.776577")  # printed at six digits: rounded the other way
    b = _write(tmp_path / "b", rows, report, cpu="Intel Xeon", hashes=("0.099 cc", "0.199 dd"))
    code, out = _compare(capsys, a, b)
    assert code == 0
    assert out.splitlines()[0].startswith("recorded on different machines")
    assert out.splitlines()[1] == "the same (numbers within 1e-12, the discrete values exact)"
    code, out = _compare(capsys, a, b, "--exact")
    assert (code, out) == (1, "differ: rec.csv, base_log.csv, stdout.txt, state.txt\n")


@pytest.mark.parametrize("row, column, value, says", [
    (1, 3, -0.6813476888113997 * (1 + 1e-10),
     "RobotToWheels.out[0] at t = 0.001: -0.6813476888113997 against -0.68134768887953"),
    (2, 1, 1008.0, "Soem.Slave_1001.encoder1.value at t = 0.002: 1007.0 against 1008.0, exact"),
    (1, 2, 0.0, "Safety.enable at t = 0.001: 1.0 against 0.0, exact"),
    (1, 4, math.nan, "Controller.jointErrors[0]: NaN at other times, from t = 0.001"),
    (2, 4, -math.inf, "Controller.jointErrors[0] at t = 0.002: -0.001 against -inf"),
    (2, 0, 0.0021, "time at t = 0.002: 0.002 against 0.0021, exact"),
])
def test_across_machines_a_real_difference_is_named(tmp_path, capsys, row, column, value, says):
    a = _write(tmp_path / "a", _rows())
    rows = _rows()
    rows[row, column] = value
    code, out = _compare(capsys, a, _write(tmp_path / "b", rows, cpu="Intel Xeon"))
    assert code == 1
    assert out.splitlines()[-1].startswith(f"differ: rec.csv ({says}")


def test_the_report_keeps_its_words_and_its_numbers_to_the_last_digit(tmp_path, capsys):
    a = _write(tmp_path / "a", _rows())
    for i, (old, new, says) in enumerate([("false;", "true;", "'false;' against 'true;'"),
                                          ("0.776576", "0.776578", "0.776576 against 0.776578"),
                                          ("0.0266663", "0.0266", "0.0266663 against 0.0266")]):
        b = _write(tmp_path / f"b{i}", _rows(), REPORT.replace(old, new), cpu="Intel Xeon")
        code, out = _compare(capsys, a, b)
        assert (code, out.splitlines()[-1]) == (1, f"differ: stdout.txt ({says})")


def test_a_tolerance_can_be_asked_for_on_one_machine(tmp_path, capsys):
    a = _write(tmp_path / "a", _rows())
    rows = _rows()
    rows[1, 3] *= 1 + 1e-10
    b = _write(tmp_path / "b", rows)
    assert _compare(capsys, a, b, "--rtol", "1e-9")[0] == 0
    assert _compare(capsys, a, b)[0] == 1


def test_last_printed_digit():
    assert golden._last_digit("0.776576") == pytest.approx(1e-6)
    assert golden._last_digit("3") == 1.0
    assert golden._last_digit("1.5e-3") == pytest.approx(1e-4)


def test_machine_names_what_decides_the_last_bits(monkeypatch):
    monkeypatch.setenv("OPENBLAS_CORETYPE", "Haswell")
    text = golden.machine()
    assert f"numpy: {np.__version__}" in text and "blas: " in text and "libc: " in text
    assert "OPENBLAS_CORETYPE=Haswell" in text.splitlines()
