"""Signal::TraceCrash: the black box SERGIO's tracing script deploys (tue-interfaces.md,
"Tracing"): what a row holds, the ring, the file it writes at stop and where."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from blocks.signal.trace_crash import TraceCrash
from deployer.core import State, component_type
from deployer.core.types import lookup_type
from deployer.testing import Harness

def read(path: Path) -> tuple[list[str], np.ndarray]:
    """The header and the numbers of a TraceCrash file."""
    lines = path.read_text().splitlines()
    header = lines[0].split("\t")
    rows = np.array([[float(v) for v in line.split("\t")] for line in lines[1:]])
    return header, rows


def black_box(tmp_path: Path, sizes: list[float], rows: int, period: float = 0.0, **kw) -> Harness:
    """A started TraceCrash named Tracing writing ``tmp_path/crash.dat``; ``kw``: more properties."""
    props = {"vector_sizes": sizes, "buffersize": rows, "filename": str(tmp_path / "crash.dat"), **kw}
    h = Harness(TraceCrash, props, name="Tracing", period=period)
    assert h.configured and h.started, h.comp.last_error
    return h


# -- the interface ------------------------------------------------------------------------
def test_default_properties() -> None:
    comp = TraceCrash("Tracing")
    assert comp.buffersize == 16384 and comp.property("buffersize").type == "int"
    assert comp.filename == "data.txt" and comp.property("filename").type == "string"
    assert comp.Ts == 0.001 and comp.property("Ts").type == "double"
    assert comp.property("vector_sizes").type == "array"
    assert component_type("Signal::TraceCrash") is TraceCrash


def test_configure_makes_an_event_port_in1_and_data_ports_in2_to_inN() -> None:
    comp = TraceCrash("Tracing")
    assert not [p for p in comp.ports if p.startswith("in")]
    comp.vector_sizes = np.array([3.0, 3.0, 4.0])
    assert comp.configure(), comp.last_error
    ins = {name: port for name, port in comp.ports.items() if name.startswith("in")}
    assert sorted(ins) == ["in1", "in2", "in3"]
    assert [ins[n].event for n in ("in1", "in2", "in3")] == [True, False, False]
    assert [ins[n].size for n in ("in1", "in2", "in3")] == [3, 3, 4]
    assert {p.type for p in ins.values()} == {lookup_type("doubles").name}


def test_a_second_configure_keeps_the_connections_of_ports_it_keeps(tmp_path: Path) -> None:
    h = black_box(tmp_path, [2.0, 1.0, 1.0], 4)
    h.comp.stop()
    h.comp.vector_sizes = np.array([2.0, 3.0])
    assert h.comp.configure(), h.comp.last_error
    assert "in3" not in h.comp.ports
    assert h.comp.ports["in1"].connected() and not h.comp.ports["in2"].connected()
    assert h.comp.ports["in2"].size == 3


@pytest.mark.parametrize("props, named", [
    ({}, "vector_sizes"),                                      # the default: no inputs given
    ({"vector_sizes": [3.0, 2.5]}, "vector_sizes"),
    ({"vector_sizes": [3.0, 0.0]}, "vector_sizes"),
    ({"vector_sizes": [3.0, math.nan]}, "vector_sizes"),
    ({"vector_sizes": [3.0], "buffersize": 0}, "buffersize"),
    ({"vector_sizes": [3.0], "Ts": 0.0}, "Ts"),
    ({"vector_sizes": [3.0], "filename": ""}, "filename"),
])
def test_configure_refuses_bad_properties_naming_them(props: dict, named: str) -> None:
    comp = TraceCrash("Tracing")
    for k, v in props.items():
        comp.property(k).set(v)
    assert not comp.configure()
    assert comp.state == State.PreOperational
    assert comp.last_error.startswith("Tracing: ") and named in comp.last_error


# -- what a row holds ------------------------------------------------------------------------
def test_first_update_stores_nothing_and_inputs_without_new_data_read_minus_one(tmp_path: Path) -> None:
    h = black_box(tmp_path, [2.0, 1.0], 5)
    h.feed("in2", [9.0])                       # waiting before the first update: not stored
    h.run({"in1": np.array([0.0, 0.5])})       # the first update: consumed, nothing stored
    for k in range(1, 4):
        if k != 2:
            h.feed("in2", np.array([10.0 * k]))
        h.run({"in1": np.array([k, -k], dtype=float)})
    h.comp.stop()
    _, rows = read(tmp_path / "crash.dat")
    assert rows[:, 1:].tolist() == [
        [-1.0, -1.0, -1.0],                    # unwritten rows hold -1
        [-1.0, -1.0, -1.0],
        [1.0, -1.0, 10.0],
        [2.0, -2.0, -1.0],                     # in2 had no new data
        [3.0, -3.0, 30.0],
    ]


def test_an_update_without_new_data_on_in1_stores_minus_one_for_it(tmp_path: Path) -> None:
    """With a periodic activity the component runs whether or not ``in1`` has new data."""
    h = black_box(tmp_path, [1.0, 2.0], 3, period=0.001)
    h.step()                                   # the first update
    h.feed("in2", np.array([4.0, 5.0]))
    h.step()
    h.feed("in1", np.array([7.0]))
    h.step()
    h.comp.stop()
    _, rows = read(tmp_path / "crash.dat")
    assert rows[:, 1:].tolist() == [[-1.0, -1.0, -1.0], [-1.0, 4.0, 5.0], [7.0, -1.0, -1.0]]


def test_the_ring_keeps_the_last_buffersize_rows_oldest_first(tmp_path: Path) -> None:
    """Rows overwritten after the ring wrapped hold the new row only: an input without new
    data then reads -1, not what the row held a lap earlier."""
    h = black_box(tmp_path, [1.0, 1.0], 4)
    h.run({"in1": np.array([-99.0])})          # the first update
    for k in range(1, 11):
        if k <= 6 or k == 9:
            h.feed("in2", np.array([100.0 + k]))
        h.run({"in1": np.array([float(k)])})
    np.testing.assert_array_equal(h.comp.rows(), [[7.0, -1.0], [8.0, -1.0], [9.0, 109.0], [10.0, -1.0]])
    h.comp.stop()
    _, rows = read(tmp_path / "crash.dat")
    assert rows[:, 1:].tolist() == [[7.0, -1.0], [8.0, -1.0], [9.0, 109.0], [10.0, -1.0]]
    assert rows[:, 0].tolist() == pytest.approx([0.0, 0.001, 0.002, 0.003], abs=1e-12)


def test_nan_and_inf_are_stored_as_they_came(tmp_path: Path) -> None:
    h = black_box(tmp_path, [3.0], 2)
    h.run({"in1": np.zeros(3)}, n=2)
    h.run({"in1": np.array([math.nan, math.inf, -math.inf])})
    h.comp.stop()
    last = (tmp_path / "crash.dat").read_text().splitlines()[-1].split("\t")
    assert last[1:] == [" nan", " inf", "-inf"]


def test_a_sample_of_another_size_is_fitted_and_reported_once_per_port_until_the_next_start(
        tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    h = black_box(tmp_path, [3.0, 2.0], 4)
    with caplog.at_level("WARNING", logger="deployer"):
        h.run({"in1": np.zeros(3)})
        for _ in range(3):
            h.run({"in1": np.array([1.0, 2.0]), "in2": [5.0, 6.0, 7.0, 8.0]})
        h.run({"in1": np.array([1.0, 2.0, 3.0]), "in2": np.array([5.0, 6.0])})
    np.testing.assert_array_equal(h.comp.rows()[-2:], [[1.0, 2.0, 0.0, 5.0, 6.0],   # 0 for missing, extra ignored
                                                       [1.0, 2.0, 3.0, 5.0, 6.0]])
    said = [r.getMessage() for r in caplog.records if "are expected" in r.getMessage()]
    assert said == [   # the library's one rule, deployer/core/samples.py
        "Tracing: input in1 received 2 values where 3 are expected: the missing elements read as 0 "
        "(RTT checks the type of a connection, not the size) (reported once until the next start)",
        "Tracing: input in2 received 4 values where 2 are expected: the extra elements are ignored "
        "(RTT checks the type of a connection, not the size) (reported once until the next start)",
    ]
    caplog.clear()
    h.comp.stop()
    assert h.comp.start()
    with caplog.at_level("WARNING", logger="deployer"):
        h.run({"in1": np.zeros(1)}, n=3)
    assert len([r for r in caplog.records if "input in1 received 1 values" in r.getMessage()]) == 1


def test_a_sample_that_is_not_numbers_is_stored_as_nan_and_reported(
        tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    h = black_box(tmp_path, [2.0], 2)
    with caplog.at_level("ERROR", logger="deployer"):
        h.run({"in1": np.zeros(2)})
        h.run({"in1": np.array(["a", "b"])}, n=2)
    assert h.comp.state == State.Running
    assert np.isnan(h.comp.rows()).all()
    assert len([r for r in caplog.records if "input in1 received a list of 2 elements (one is string 'a')" in r.getMessage()]) == 1


# -- the file ------------------------------------------------------------------------------
def test_the_file_format(tmp_path: Path) -> None:
    """Tab-separated; header ``Time`` then ``inK[j]``; every row, time ``k Ts``; ``% .6e``."""
    h = black_box(tmp_path, [2.0, 1.0], 3, Ts=0.25)
    h.run({"in1": np.zeros(2)})
    h.run({"in1": np.array([1.5, -0.000123456789]), "in2": np.array([123456789.0])})
    h.comp.stop()
    assert (tmp_path / "crash.dat").read_text() == (
        "Time\tin1[0]\tin1[1]\tin2[0]\n"
        " 0.000000e+00\t-1.000000e+00\t-1.000000e+00\t-1.000000e+00\n"
        " 2.500000e-01\t-1.000000e+00\t-1.000000e+00\t-1.000000e+00\n"
        " 5.000000e-01\t 1.500000e+00\t-1.234568e-04\t 1.234568e+08\n")


def test_stop_without_a_sample_writes_every_row_as_minus_one(tmp_path: Path) -> None:
    h = black_box(tmp_path, [3.0, 3.0, 4.0], 10000)
    h.comp.stop()
    header, rows = read(tmp_path / "crash.dat")
    assert header == ["Time", "in1[0]", "in1[1]", "in1[2]", "in2[0]", "in2[1]", "in2[2]",
                      "in3[0]", "in3[1]", "in3[2]", "in3[3]"]
    assert rows.shape == (10000, 11) and (rows[:, 1:] == -1.0).all()
    np.testing.assert_allclose(rows[:, 0], np.arange(10000) * 0.001, rtol=1e-6, atol=0)


def test_each_start_begins_a_new_black_box_and_each_stop_rewrites_the_file(tmp_path: Path) -> None:
    """A part stopped after a trip, restarted and stopped again: the second file holds the
    second run only (the first update after the restart stores nothing, so the sample
    written while it was stopped is not in it)."""
    h = black_box(tmp_path, [1.0], 4)
    h.run({"in1": np.array([0.0])})
    h.run({"in1": np.array([1.0])}, n=3)
    h.comp.stop()
    assert read(tmp_path / "crash.dat")[1][:, 1].tolist() == [-1.0, 1.0, 1.0, 1.0]
    h.run({"in1": np.array([2.0])})            # written while stopped
    assert h.comp.start()
    h.run({"in1": np.array([3.0])}, n=2)
    h.comp.stop()
    assert read(tmp_path / "crash.dat")[1][:, 1].tolist() == [-1.0, -1.0, -1.0, 3.0]


def test_buffersize_changed_after_configure_applies_at_start(tmp_path: Path) -> None:
    h = black_box(tmp_path, [1.0], 4)
    h.comp.stop()
    h.comp.buffersize = 6
    assert h.comp.start()
    h.comp.stop()
    assert read(tmp_path / "crash.dat")[1].shape == (6, 2)


def test_a_component_entering_exception_writes_its_black_box(tmp_path: Path) -> None:
    h = black_box(tmp_path, [1.0], 3)
    h.run({"in1": np.array([0.0])})
    h.run({"in1": np.array([4.0])})
    h.comp.exception()
    assert read(tmp_path / "crash.dat")[1][:, 1].tolist() == [-1.0, -1.0, 4.0]


def test_a_missing_folder_sends_the_file_to_the_working_folder_and_says_so(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture) -> None:
    monkeypatch.chdir(tmp_path)
    robot = tmp_path / "home" / "amigo" / "ros" / "data"
    h = black_box(tmp_path, [1.0], 2, filename=str(robot / "sergio_crash.dat"))
    h.run({"in1": np.array([0.0])})
    h.run({"in1": np.array([6.0])})
    with caplog.at_level("WARNING", logger="deployer"):
        assert h.comp.stop()
    assert not (tmp_path / "home").exists()    # no robot folder made
    assert read(tmp_path / "sergio_crash.dat")[1][:, 1].tolist() == [-1.0, 6.0]
    said = [r.getMessage() for r in caplog.records]
    assert said == [f"Tracing: folder {robot} of {robot / 'sergio_crash.dat'} does not exist: writing "
                    f"{tmp_path / 'sergio_crash.dat'} instead (reported once until the next configure)"]


def test_a_failed_write_is_an_error_naming_the_file_and_the_reason(
        tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    target = tmp_path / "crash.dat"
    target.mkdir()                             # the file's name is taken by a folder
    h = black_box(tmp_path, [1.0], 2)
    with caplog.at_level("ERROR", logger="deployer"):
        assert h.comp.stop()
    assert h.comp.state == State.Stopped
    said = [r.getMessage() for r in caplog.records if r.levelname == "ERROR"]
    assert len(said) == 1 and str(target) in said[0] and "Is a directory" in said[0], said


# -- the real tracing script ----------------------------------------------------------------
TRACE_ALWAYS_ODOM = """\
import("rtt_control_components")
loadComponent("Errors", "SOURCES::ConstantSignal")
setActivity("Errors", 0.001, HighestPriority, ORO_SCHED_RT)
Errors.vector_size = 3
Errors.value = array(0.1, -0.2, 0.3)
Errors.configure
loadComponent("Effort", "SOURCES::ConstantSignal")
setActivity("Effort", 0.001, HighestPriority, ORO_SCHED_RT)
Effort.vector_size = 3
Effort.value = array(10.0, 20.0, 30.0)
Effort.configure
loadComponent("Vel", "SOURCES::ConstantSignal")
setActivity("Vel", 0.001, HighestPriority, ORO_SCHED_RT)
Vel.vector_size = 4
Vel.value = array(1.0, 2.0, 3.0, 4.0)
Vel.configure

loadComponent("Supervisor", "SUPERVISORY::Supervisor")
setActivity("Supervisor", 0.01, LowestPriority, ORO_SCHED_OTHER)
Supervisor.configure
Supervisor.CreateRobotObject("sergio", strings("base"))
Supervisor.AddBodyPart(1, "base", false, false, true)
Supervisor.AddAllwaysOnPeer("Errors")
Supervisor.AddAllwaysOnPeer("Effort")
Supervisor.AddAllwaysOnPeer("Vel")

# as tracing/trace_always_odom.ops deploys it
loadComponent("Tracing", "Signal::TraceCrash")
setActivity("Tracing", 0.0, LowestPriority, ORO_SCHED_OTHER)
Tracing.vector_sizes = array(3.0, 3.0, 4.0)
Tracing.buffersize = 10000
Tracing.filename = "/home/amigo/ros/data/sergio_crash.dat"
Tracing.configure
connect("Errors.out", "Tracing.in1", ConnPolicy())
connect("Effort.out", "Tracing.in2", ConnPolicy())
connect("Vel.out", "Tracing.in3", ConnPolicy())
Supervisor.AddEnabledPeer("Tracing", 1)

Supervisor.start
Supervisor.StartBodyPart("base")
waitForInterrupt()
"""


def test_the_real_tracing_script_leaves_its_black_box_in_the_working_folder(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture) -> None:
    from deployer.cli import main
    if Path("/home/amigo/ros/data").is_dir():
        pytest.skip("this machine has the robot's data folder")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "trace_always_odom.ops").write_text(TRACE_ALWAYS_ODOM)
    with caplog.at_level("WARNING", logger="deployer"):
        status = main([str(tmp_path / "trace_always_odom.ops"), "--duration", "0.05", "--quiet"])
    assert status == 0
    assert not Path("/home/amigo/ros/data").exists(), "the run made the robot's folder"
    header, rows = read(tmp_path / "sergio_crash.dat")
    assert len(header) == 11 and rows.shape == (10000, 11)
    stored = rows[(rows[:, 1:] != -1.0).any(axis=1)]
    # one row per tick the source wrote, but the first (which only clears the inputs)
    assert len(stored) == 49
    np.testing.assert_allclose(stored[:, 1:], [[0.1, -0.2, 0.3, 10, 20, 30, 1, 2, 3, 4]] * 49, rtol=1e-6)
    assert (rows[:-49, 1:] == -1.0).all()      # the unwritten rows first, the newest last
    said = [r.getMessage() for r in caplog.records if "sergio_crash.dat" in r.getMessage()]
    assert len(said) == 1 and "/home/amigo/ros/data" in said[0] and str(tmp_path / "sergio_crash.dat") in said[0]
