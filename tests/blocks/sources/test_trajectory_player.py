"""SOURCES::TrajectoryPlayer: CSV files and registered trajectories on the engine clock."""
import logging

import numpy as np
import pytest

from deployer.testing import Harness

from blocks.sources.trajectory_player import (TrajectoryPlayer, lookup_trajectory,
                                              register_trajectory, trajectory_names)
from deployer.core.errors import PropertyTypeError

TIMES = np.array([0.0, 0.004, 0.010])
VALUES = np.array([[0.0, 1.0], [0.4, 1.0], [0.4, -2.0]])


@pytest.fixture
def csv_file(tmp_path):
    path = tmp_path / "traj.csv"
    rows = ["t,x,y"] + [f"{t},{a},{b}" for t, (a, b) in zip(TIMES, VALUES)]
    path.write_text("\n".join(rows) + "\n")
    return str(path)


def test_plays_a_csv_with_linear_interpolation_then_holds_and_finishes(csv_file):
    h = Harness(TrajectoryPlayer, {"vector_size": 2, "file": csv_file}, period=0.001)
    assert h.started, h.comp.last_error
    h.step(15)
    got = np.array(h.outputs("out"))
    t = np.minimum(np.arange(15) * 0.001, TIMES[-1])
    expected = np.column_stack([np.interp(t, TIMES, VALUES[:, j]) for j in range(2)])
    np.testing.assert_allclose(got, expected, atol=1e-12)
    done = h.outputs("done")
    assert done[:10] == [False] * 10 and all(done[10:])
    assert h.engine.finish_reason == "uut finished: trajectory done"


def test_loop_restarts_and_never_finishes(csv_file):
    h = Harness(TrajectoryPlayer, {"vector_size": 2, "file": csv_file, "loop": True}, period=0.001)
    h.step(25)
    got = np.array(h.outputs("out"))
    np.testing.assert_allclose(got[12], [0.2, 1.0], atol=1e-9)  # t = 12 ms plays 2 ms
    np.testing.assert_allclose(got[20], VALUES[0], atol=1e-9)
    assert not any(h.outputs("done")) and h.engine.finish_reason == ""


def test_registered_table_and_function():
    register_trajectory("test_square", ([0.0, 0.002, 0.003], [[0.0], [2.0], [2.0]]))
    assert "test_square" in trajectory_names() and "ramp" in trajectory_names()
    h = Harness(TrajectoryPlayer, {"vector_size": 1, "trajectory": "test_square"}, period=0.001)
    h.step(5)
    assert [s[0] for s in h.outputs("out")] == [0.0, 1.0, 2.0, 2.0, 2.0]

    register_trajectory("test_sine", lambda t: np.column_stack([np.sin(t), np.cos(t), t]), duration=0.005)
    h = Harness(TrajectoryPlayer, {"vector_size": 3, "trajectory": "test_sine"}, period=0.001)
    h.step(8)
    got = np.array(h.outputs("out"))
    t = np.minimum(np.arange(8) * 0.001, 0.005)
    np.testing.assert_allclose(got, np.column_stack([np.sin(t), np.cos(t), t]), atol=1e-12)
    assert h.outputs("done")[5] and not h.outputs("done")[4]

    register_trajectory("test_forever", lambda t: t)  # no duration: never done
    h = Harness(TrajectoryPlayer, {"vector_size": 1, "trajectory": "test_forever"}, period=0.001)
    h.step(100)
    assert not any(h.outputs("done")) and h.output("out")[0] == pytest.approx(0.099)


def test_time_zero_is_the_start(csv_file):
    h = Harness(TrajectoryPlayer, {"vector_size": 2, "file": csv_file}, period=0.001, start=False)
    h.step(7)
    assert h.comp.start()
    h.step(1)
    np.testing.assert_array_equal(h.output("out"), VALUES[0])


def test_configuration_errors_name_what_is_wrong(csv_file, tmp_path):
    h = Harness(TrajectoryPlayer, {"vector_size": 3, "file": csv_file}, period=0.001)
    assert not h.configured
    assert "2 value columns" in h.comp.last_error and "vector_size is 3" in h.comp.last_error
    h = Harness(TrajectoryPlayer, {"vector_size": 1, "trajectory": "rampp"}, period=0.001)
    assert not h.configured and "rampp" in h.comp.last_error and "did you mean: ramp" in h.comp.last_error
    h = Harness(TrajectoryPlayer, {"vector_size": 2, "file": csv_file, "trajectory": "ramp"})
    assert not h.configured and "uut: property trajectory and file: set exactly one of them" in h.comp.last_error
    h = Harness(TrajectoryPlayer, {"vector_size": 0, "file": csv_file})
    assert not h.configured and "vector_size" in h.comp.last_error and "at least 1" in h.comp.last_error
    h = Harness(TrajectoryPlayer, {"vector_size": 2, "file": str(tmp_path / "missing.csv")})
    assert not h.configured and "missing.csv" in h.comp.last_error
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x\n0,1\n0.5,2\n0.5,3\n")
    h = Harness(TrajectoryPlayer, {"vector_size": 1, "file": str(bad)})
    assert not h.configured and "rise strictly" in h.comp.last_error


def test_lookup_unknown_name_raises_with_suggestions():
    with pytest.raises(KeyError, match="did you mean"):
        lookup_trajectory("rmap")
    with pytest.raises(ValueError):
        register_trajectory("test_bad", ([0.0, 1.0], [[1.0]]))


def test_a_function_giving_nan_or_the_wrong_width_is_written_not_held(caplog):
    register_trajectory("test_gap", lambda t: np.array([np.nan if 0.0015 < t[0] < 0.0035 else 1.0, 2.0]))
    h = Harness(TrajectoryPlayer, {"vector_size": 2, "trajectory": "test_gap"}, period=0.001)
    with caplog.at_level(logging.ERROR, logger="deployer"):
        h.step(5)
    got = np.array(h.outputs("out"))
    assert len(got) == 5 and np.isnan(got[2:4, 0]).all() and got[4].tolist() == [1.0, 2.0]
    assert sum("written as they are" in r.getMessage() for r in caplog.records) == 1
    register_trajectory("test_widening", lambda t: np.zeros(1 if t[0] < 0.002 else 3))
    h = Harness(TrajectoryPlayer, {"vector_size": 1, "trajectory": "test_widening"}, period=0.001)
    h.step(3)
    assert [s[0] for s in h.outputs("out")[:2]] == [0.0, 0.0] and np.isnan(h.output("out")[0])


def test_the_source_cannot_change_while_playing(csv_file):
    h = Harness(TrajectoryPlayer, {"vector_size": 2, "file": csv_file}, period=0.001)
    with pytest.raises(PropertyTypeError, match="file cannot change while uut runs"):
        h.comp.property("file").set("other.csv")
    with pytest.raises(PropertyTypeError, match="trajectory cannot change while uut runs"):
        h.comp.property("trajectory").set("ramp")
    assert h.comp.file == csv_file and h.comp.trajectory == ""
    h.step(3)
    assert len(h.outputs("out")) == 3


def test_a_trajectory_that_ends_tells_the_engine_when_for_the_progress_eta():
    from blocks.sources.trajectory_player import register_trajectory
    register_trajectory("eta_test", (np.array([0.0, 2.5]), np.array([[0.0], [1.0]])))
    h = Harness(TrajectoryPlayer, {"vector_size": 1, "trajectory": "eta_test"}, period=0.001)
    assert h.engine.expected_end == pytest.approx(2.5)
    looping = Harness(TrajectoryPlayer, {"vector_size": 1, "trajectory": "eta_test", "loop": True},
                      period=0.001)
    assert looping.engine.expected_end is None
