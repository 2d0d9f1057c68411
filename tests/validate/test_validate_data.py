"""Reading axis logs: column mapping, delimiters and every kind of bad input."""

from pathlib import Path

import numpy as np
import pytest

from validate.data import parse_columns, read_axis_csv
from analysis.errors import InputError


def write(tmp_path: Path, text: str, name: str = "log.csv") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_reads_mapped_columns(tmp_path):
    path = write(tmp_path, "time,pos,force\n0,0.1,1\n0.01,0.2,2\n0.02,0.3,3\n")
    data = read_axis_csv(path, parse_columns("t=time,q=pos,u=force"))
    np.testing.assert_allclose(data.t, [0, 0.01, 0.02])
    np.testing.assert_allclose(data.q, [0.1, 0.2, 0.3])
    np.testing.assert_allclose(data.u, [1, 2, 3])
    assert data.qd is None and data.r is None


def test_semicolon_delimiter_and_default_names(tmp_path):
    path = write(tmp_path, "t;qd;u;r\n0;1;2;3\n1;1;2;3\n")
    data = read_axis_csv(path)
    np.testing.assert_allclose(data.qd, [1, 1])
    np.testing.assert_allclose(data.r, [3, 3])


@pytest.mark.parametrize("spec, message", [
    ("t=time,x=pos", "unknown logical name 'x'"),
    ("t", "expected NAME=HEADER"),
    ("q=", "expected NAME=HEADER"),
])
def test_bad_column_spec(spec, message):
    with pytest.raises(InputError, match=message):
        parse_columns(spec)


@pytest.mark.parametrize("text, message", [
    ("t,q\n0,1\n1,2\n", r"no column 'u' for u \(actuator effort\); columns are: t, q"),
    ("t,u\n0,1\n1,2\n", "needs a position column 'q'"),
    ("t,q,u\n0,1,1\n1,nan,2\n", r"line 3: column 'q' \(q\) is not a finite number \(empty or nan\)"),
    ("t,q,u\n0,1,1\n1,,2\n", r"line 3: column 'q' \(q\) is not a finite number \(empty or nan\)"),
    ("t,q,u\n0,1,1\n\n1,inf,2\n", r"line 4: column 'q' \(q\) is not a finite number \(inf\)"),
    ("t,q,u\n0,1,1\n1,x,2\n", r"line 3: column 'q' is not a number: 'x'"),
    ("t,q,u\n0,1,1\n1,2\n", "line 3 has 2 values, the header has 3"),
    ("t,q,u\n0,1,1\n2,1,1\n1,1,1\n", "line 4: time column 't' is not increasing"),
    ("t,q,u\n0,1,1\n0,1,1\n", "line 3: time column 't' is not increasing"),
    ("", "empty file or no header row"),
    ("t,q,u\n0,1,1\n", "fewer than two data rows"),
])
def test_bad_input_is_one_clear_line(tmp_path, text, message):
    with pytest.raises(InputError, match=message) as info:
        read_axis_csv(write(tmp_path, text))
    assert "\n" not in str(info.value)


def test_unreadable_file(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        read_axis_csv(tmp_path / "missing.csv")
