"""SERGIO's base on the simulated bus: the whole thesis test, wrap, odometry, offsets."""
import numpy as np
import pytest

from sergio_scenario import deploy, last


def _counts(run):
    v = last(run, "Encoders.out_enc")
    return None if v is None else float(np.max(np.abs(v)))


@pytest.fixture(scope="module")
def base_test(tmp_path_factory):
    run, s = deploy("base.ops", tmp=tmp_path_factory.mktemp("base"), probes={
        "counts": _counts,
        "raw1": lambda r: getattr(last(r, "Soem.Slave_1001.encoder1"), "value", None),
        "enable": lambda r: last(r, "Safety.enable"),
    })
    yield run, s
    run.close()


def test_finishes_the_whole_test_without_a_safety_trip(base_test):
    run, s = base_test
    assert run.engine.finish_reason == "Trajectory finished: trajectory done"
    assert run.engine.now() == pytest.approx(85.0, abs=0.01)
    assert last(run, "Safety.error") is False
    assert np.all(s.array("enable")[100:] == 1.0)
    assert not run.engine.exceptions


def test_encoder_counters_wrap_and_the_unwrapped_count_passes_the_range(base_test):
    run, s = base_test
    raw = s.array("raw1")
    jumps = np.abs(np.diff(raw[np.isfinite(raw)]))
    assert np.sum(jumps > 32768) >= 10  # the 16-bit counter wrapped, many times
    assert np.nanmax(s.array("counts")) > 5 * 65536


def test_odometry_stays_right_through_the_wraps(base_test):
    run, _ = base_test
    odom = last(run, "Odometry.odom")
    truth = run.engine.components["Soem"].sim.plants["base"].truth()["pose"]
    pose = np.array([odom.pose.position.x, odom.pose.position.y])
    travelled = 14 * 4.0 * 0.75  # ~4 s at 0.75 m/s per reference
    assert np.linalg.norm(pose - truth[:2]) < 0.01 * travelled


def test_velocity_error_is_in_the_range_the_thesis_shows(base_test):
    run, _ = base_test
    stats = run.engine.components["Errors"]
    # thesis figure 2.10: the decoupled velocity controller follows 0.75 m/s "pretty
    # accurately": errors of a few cm/s at the acceleration steps, well inside the
    # safety's limits (1.0, 0.8, 1.0)
    assert np.all(stats.maximum[:2] > 0.002) and np.all(stats.maximum[:2] < 0.1)
    assert 0.005 < stats.maximum[2] < 0.3
    assert stats.count == 85001


@pytest.mark.parametrize("offsets,zero_torque", [([-18.0, -14.0, -8.0, -8.0], True),
                                                 ([0.0, 0.0, 0.0, 0.0], False)])
def test_amplifier_offsets_compensated_give_zero_torque(tmp_path, offsets, zero_torque):
    run, _ = deploy("base.ops", 0.05, {"Controller.gains": "[0.0, 0.0, 0.0]",
                                       "Offset.value": str(offsets)}, tmp=tmp_path)
    tau = run.engine.components["Soem"].sim.plants["base"].tau
    run.close()
    if zero_torque:
        assert np.all(tau == 0.0)
    else:
        assert np.all(np.abs(tau) > 1e-3)
