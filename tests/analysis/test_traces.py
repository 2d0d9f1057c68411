"""The one CSV reader of analyze and diagnose: what a user's files may look like."""

import numpy as np
import pytest

from analysis.errors import InputError
from analysis.traces import read_table


def table(tmp_path, text, columns=None, name="log.csv"):
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8"))
    return read_table(path, columns)


@pytest.mark.parametrize("text, lines", [
    ("time,a\n0,1\n0.1,2\n", [2, 3]),
    ("time,a\r\n0,1\r\n0.1,2\r\n", [2, 3]),                  # written on Windows
    ("\ufefftime,a\n0,1\n0.1,2", [2, 3]),                    # a BOM, no final newline
    ("\n\ntime,a\n0,1\n\n0.1,2\n\n", [4, 6]),                # blank lines are skipped, counted
    ("time,a,\n0,1,\n0.1,2,\n", [2, 3]),                     # trailing delimiters
    ("time;a\n0;1\n0.1;2\n", [2, 3]),                        # the header decides the delimiter
    ("time\ta\n0\t1\n0.1\t2\n", [2, 3]),
    ("time,a\n0,1\n   \n0.1,2\n", [2, 4]),                   # a line of blanks
])
def test_the_numbers_and_their_lines(tmp_path, text, lines):
    for columns in (None, ["a"]):
        trace = table(tmp_path, text, columns)
        expect = [[0.0, 1.0], [0.1, 2.0]] if columns is None else [[1.0], [2.0]]
        np.testing.assert_allclose(trace.data, expect, rtol=1e-15)
        assert trace.lines.tolist() == lines
        assert trace.file_columns[:2] == ["time", "a"]


def test_empty_cells_and_nan_are_nan(tmp_path):
    trace = table(tmp_path, "time,a,b\n0,,1\n0.1,nan,2\n0.2,3,inf\n")
    assert np.isnan(trace.data[:2, 1]).all() and np.isinf(trace.data[2, 2])
    assert trace.line(1) == 3


def test_only_the_chosen_columns_are_read(tmp_path):
    trace = table(tmp_path, "time,x,a\n0,junk,1\n0.1,junk,2\n", ["time", "a"])
    assert trace.columns == ["time", "a"] and trace.data.tolist() == [[0.0, 1.0], [0.1, 2.0]]
    trace = table(tmp_path, "time,a[0],a[1],b\n0,1,2,3\n", lambda n: n.startswith("a["))
    assert trace.columns == ["a[0]", "a[1]"] and trace.data.tolist() == [[1.0, 2.0]]


@pytest.mark.parametrize("text, message", [
    ("time,a\n0,1\n0.1,x\n", "line 3: column 'a' is not a number: 'x'"),
    ("time,a\n0,1\n0.1\n", "line 3 has 1 values, the header has 2"),
    ("time,a\n0,1,2\n", "line 2 has 3 values, the header has 2"),
    ("", "empty file or no header row"),
    ("1,2\n3,4\n", "the first line must be a header of column names"),
])
def test_malformed_files_name_the_line(tmp_path, text, message):
    for columns in (None, ["time"]):
        if "line" in message and "column 'a'" in message and columns:
            continue                                          # a column not read is not checked
        with pytest.raises(InputError, match=message):
            table(tmp_path, text, columns)


def test_unreadable_files(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        read_table(tmp_path / "absent.csv")
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00time")
    with pytest.raises(InputError, match="not a text"):
        read_table(tmp_path / "bin.csv")
