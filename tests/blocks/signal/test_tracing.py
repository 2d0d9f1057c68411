"""Signal::Tracing: the CSV text of each row."""
import csv

import numpy as np
import pytest

from blocks.signal.tracing import Tracing
from deployer.testing import Harness


def test_rows_are_the_repr_of_each_number_whatever_the_input_dtype(tmp_path):
    """A row is ``repr(float(v))`` of every entry of the inputs concatenated (float64
    inputs take a shortcut through lists of floats; other dtypes numpy's concatenation)."""
    path = tmp_path / "trace.csv"
    h = Harness(Tracing, {"vector_sizes": [3.0, 2.0], "filename": str(path)})
    rng = np.random.default_rng(4)
    fed = []
    for k in range(40):
        a = rng.normal(size=3) * 10.0 ** rng.integers(-300, 300, size=3)
        a[k % 3] = [-0.0, np.nan, np.inf, 5e-324, 0.1][k % 5]
        b = rng.normal(size=2)
        if k % 4 == 1:
            b = b.astype(np.float32)
        elif k % 4 == 2:
            b = np.array([k, -k])  # ints
        elif k % 4 == 3:
            b = list(b)  # not an array at all
        h.feed("in2", b)
        h.feed("in1", a)
        h.step()
        fed.append([repr(float(v)) for v in np.concatenate([a, b])])
    h.comp.stop()
    with open(path, newline="") as f:
        data = list(csv.reader(f))
    assert data[0] == ["time", "driver.feed_in1[0]", "driver.feed_in1[1]", "driver.feed_in1[2]",
                       "driver.feed_in2[0]", "driver.feed_in2[1]"]
    assert [row[1:] for row in data[1:]] == fed


def test_a_file_in_a_missing_folder_goes_to_the_working_folder(tmp_path, monkeypatch, caplog):
    """A robot's path (``/home/<user>/ros/data/...``) whose folder does not exist here: the
    trace is written in the working folder under its own name, the component says where,
    and the missing folder is not created."""
    monkeypatch.chdir(tmp_path)
    missing = tmp_path / "home" / "amigo" / "ros" / "data"
    with caplog.at_level("WARNING", logger="deployer"):
        h = Harness(Tracing, {"vector_sizes": [1.0], "filename": str(missing / "base_log.csv")},
                    name="Log")
        h.run({"in1": np.array([2.5])}, n=3)
        h.comp.stop()
    assert not missing.parent.exists()
    with open(tmp_path / "base_log.csv", newline="") as f:
        data = list(csv.reader(f))
    assert [row[1] for row in data[1:]] == ["2.5"] * 3
    said = [r.getMessage() for r in caplog.records if "base_log.csv" in r.getMessage()]
    assert len(said) == 1, said
    assert said[0].startswith("Log: ") and str(missing / "base_log.csv") in said[0]
    assert str(tmp_path / "base_log.csv") in said[0]


def test_a_relative_file_whose_folder_exists_is_used_as_it_is(tmp_path, monkeypatch, caplog):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "logs").mkdir()
    with caplog.at_level("WARNING", logger="deployer"):
        h = Harness(Tracing, {"vector_sizes": [1.0], "filename": "logs/trace.csv"})
        h.run({"in1": np.array([1.0])}, n=2)
        h.comp.stop()
    assert len((tmp_path / "logs" / "trace.csv").read_text().splitlines()) == 3
    assert not (tmp_path / "trace.csv").exists()
    assert not [r for r in caplog.records if "trace.csv" in r.getMessage()]


def test_an_input_that_writes_late_has_its_declared_columns_and_reads_nan_until_then(tmp_path):
    import csv
    h = Harness(Tracing, {"vector_sizes": [1.0, 2.0], "filename": str(tmp_path / "t.csv")})
    for k in range(4):
        if k >= 2:
            h.feed("in2", np.array([10.0 * k, 20.0 * k]))
        h.feed("in1", np.array([float(k)]))
        h.step()
    h.comp.stop()
    with open(tmp_path / "t.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["time", "driver.feed_in1[0]", "driver.feed_in2[0]", "driver.feed_in2[1]"]
    assert rows[1][2:] == ["nan", "nan"] and rows[4][2:] == ["30.0", "60.0"]
    assert {len(r) for r in rows} == {4}


def test_vector_sizes_cannot_change_while_it_runs(tmp_path):
    from deployer.core.errors import PropertyTypeError
    h = Harness(Tracing, {"vector_sizes": [1.0], "filename": str(tmp_path / "t.csv")})
    with pytest.raises(PropertyTypeError, match="cannot change while uut runs"):
        h.comp.property("vector_sizes").set([5.0, 5.0])
