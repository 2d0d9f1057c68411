"""SERGIO's torso on the simulated bus: calliper initialisation, enable, brakes, the test."""
import numpy as np
import pytest

from sergio_scenario import deploy, last


def _bool(msg):
    return None if msg is None else float(getattr(msg, "data", msg))


@pytest.fixture(scope="module")
def start_up(tmp_path_factory):
    run, s = deploy("torso.ops", 1.5, tmp=tmp_path_factory.mktemp("torso"), probes={
        "enable": lambda r: _bool(last(r, "Safety.enable")),
        "initialised": lambda r: _bool(last(r, "Calipers.out_safe")),
        "brakes": lambda r: float(r.engine.components["Soem"].sim.plants["torso"].truth()["brakes_holding"].all()),
    })
    yield run, s
    run.close()


def test_encoders_start_from_the_callipers(start_up):
    run, _ = start_up
    reset = last(run, "Calipers.out_reset")
    truth0 = np.array([0.26, 0.40])  # sergio/params/torso.yaml initial.spindle_lengths
    assert reset is not None
    assert np.allclose(reset, truth0, atol=2e-4)  # 0.01 mm calliper bits through the geometry


def test_safety_refuses_to_enable_before_initialisation(start_up):
    _, s = start_up
    enable, init = s.array("enable"), s.array("initialised")
    assert np.nanmax(enable) == 1.0  # it does enable, once initialised
    first_enable = int(np.argmax(enable == 1.0))
    first_init = int(np.argmax(init == 1.0))
    assert first_enable >= first_init
    assert not np.any(enable[~(init == 1.0)] == 1.0)


def test_brakes_hold_until_the_loop_is_on(start_up):
    _, s = start_up
    brakes, enable = s.array("brakes"), s.array("enable")
    assert brakes[0] == 1.0
    assert np.all(brakes[enable != 1.0] == 1.0)
    assert brakes[-1] == 0.0  # released once enabled (DigitalOuts waits 1 s after start)


def test_tracks_the_start_without_a_trip(start_up):
    run, _ = start_up
    assert last(run, "Safety.error") is False
    assert run.engine.components["SpindleErrors"].maximum.max() < 0.0015
