"""The generator family the diagnosis is measured on: the logs obey the model they claim to."""

from dataclasses import replace

import numpy as np
import pytest

from validate.basis import predict
from validate.closed_loop import Controller, Rig, simulate, truth_delay
from validate.derivatives import States
from validate.family import CAUSES, HELDOUT, TUNING, draw_case
from validate.model import EffortModel
from validate.trajectories import moves, multisine


def _exact(t, q, qd, qdd):
    n = t.size
    return States(t=t, u=np.zeros(n), q=q, qd=qd, qdd=qdd, eps=np.zeros(n),
                  valid=np.ones(n, dtype=bool), segments=(slice(0, n),), windows=(1,), max_delay=0.0)


@pytest.mark.parametrize("dead", [0, 3])
def test_the_logged_effort_is_the_model_at_the_delayed_states(dead):
    """Noise-free: the command equals the plant's effort model at the true states shifted by
    the dead time and the hold's half cycle (what truth_delay says)."""
    fs = 1000.0
    t = np.arange(0.0, 6.0, 1.0 / fs)
    ref = multisine(t, np.random.default_rng(1), 0.2, 1.0, 1.5)
    plant = EffortModel(inertia=0.02, viscous=0.1, gravity_amplitude=1.0, gravity_phase=0.2)
    controller = Controller(kind="pid", kp=0.02 * 60**2, kd=2 * 0.8 * 0.02 * 60, ki=50.0,
                            d_filter=1 / 600, model=plant)
    rig = Rig(resolution=1e-6, dead_cycles=dead)
    sim = simulate(plant, ref, controller, rig, seed=0)
    delay = truth_delay(rig, fs, controller)
    shift = t + delay
    q = np.interp(shift, t, sim.q)
    qd = np.interp(shift, t, sim.qd)
    qdd = np.interp(shift, t, np.gradient(sim.qd, 1 / fs))
    model = predict(plant, _exact(t, q, qd, qdd))
    inner = slice(500, -500)
    error = np.sqrt(np.mean((sim.data.u - model)[inner] ** 2))
    assert error < 2e-3 * np.sqrt(np.mean(sim.data.u[inner] ** 2))


def test_a_case_is_its_seed():
    a, b = draw_case("tuning", 1234, ("offset",)), draw_case("tuning", 1234, ("offset",))
    np.testing.assert_allclose(a.data.u, b.data.u, rtol=1e-12)
    assert a.effects == b.effects and a.meta == b.meta
    assert draw_case("tuning", 1235, ("offset",)).meta != a.meta


def test_the_held_out_family_is_broader_than_the_tuning_one():
    for field in ("plants", "controllers", "trajectories"):
        assert set(getattr(TUNING, field)) < set(getattr(HELDOUT, field))
    assert HELDOUT.noise[0] <= TUNING.noise[0] and HELDOUT.noise[1] >= TUNING.noise[1]
    assert HELDOUT.process_noise and not TUNING.process_noise


@pytest.mark.parametrize("cause", CAUSES)
def test_an_effect_has_the_magnitude_drawn(cause):
    case = draw_case("tuning", 77, (cause,))
    (effect,) = case.effects
    assert 0.05 <= effect.magnitude <= 0.5 or cause == "time_delay"
    assert effect.truth != effect.nominal
    if cause != "time_delay":
        assert case.truth.delay == case.nominal.delay


def test_trajectories_move_both_ways_and_stand_still():
    t = np.arange(0.0, 12.0, 1e-3)
    ref = moves(t, np.random.default_rng(3), 0.0, 1.0, 1.5, "trapezoid")
    assert ref.qd.max() > 0.5 and ref.qd.min() < -0.5 and np.mean(ref.qd == 0.0) > 0.05
    np.testing.assert_allclose(np.gradient(ref.q, t), ref.qd, atol=2e-2)


def test_open_loop_rig_logs_the_model_effort():
    case = draw_case(replace(HELDOUT, controllers=("open_loop",), process_noise=False,
                             effort_quantum=False), 5, ())
    assert case.meta["controller"] == "open_loop" and case.meta["tracking_rms"] == 0.0
    assert np.std(case.sim.noise) == pytest.approx(case.meta["effort_noise"], rel=0.1)
