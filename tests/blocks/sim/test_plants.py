"""The stand-in InertiaPlant against an ODE solver, and the plant loader's fallback rules."""
from __future__ import annotations

import logging
import sys
import types

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from blocks.sim.plants import InertiaPlant, PlantError, build_plant, check_plant

RNG = np.random.default_rng(0)


def test_constant_torque_against_viscous_friction_matches_the_ode():
    j, b, tau, dt = 2e-4, 1e-3, 0.02, 1e-3
    p = InertiaPlant(None, RNG, {"n_motors": 1, "inertia": j, "viscous": b})
    p.set_motor_torques(np.array([tau]))
    for _ in range(500):
        p.step(dt)
    sol = solve_ivp(lambda t, x: [x[1], (tau - b * x[1]) / j], (0, 0.5), [0.0, 0.0], rtol=1e-10, atol=1e-12)
    angle, vel = sol.y[:, -1]
    assert p.velocities[0] == pytest.approx(vel, rel=2e-3)  # first-order accurate in dt
    assert p.motor_angles()[0] == pytest.approx(angle, rel=5e-3)


def test_coulomb_friction_sticks_below_and_slides_above_its_level():
    p = InertiaPlant(None, RNG, {"n_motors": 2, "inertia": 1e-4, "coulomb": 0.01})
    p.set_motor_torques(np.array([0.009, 0.015]))
    for _ in range(10):
        p.step(1e-3)
    assert p.velocities[0] == 0.0
    assert p.velocities[1] == pytest.approx((0.015 - 0.01) / 1e-4 * 0.01)
    p.set_motor_torques(np.array([0.0, 0.0]))  # it decelerates to rest, never backwards
    for _ in range(200):
        p.step(1e-3)
    assert p.velocities[1] == 0.0


def test_brakes_and_blocked_motors_hold_and_lifted_ones_are_lighter():
    p = InertiaPlant(None, RNG, {"n_motors": 3, "inertia": 1e-4, "load_torque": [0.0, 0.0, 0.01],
                                 "lifted_ratio": 0.5, "targets": {"a": 0, "b": 1, "c": 2}})
    assert p.inject("wheel_blocked", "a", True)
    assert p.inject("wheel_lifted", "b", True)
    assert not p.inject("wheel_melted", "a", True) and not p.inject("wheel_blocked", "z", True)
    p.set_brakes(np.array([False, False, True]))
    p.set_motor_torques(np.array([1.0, 0.001, 1.0]))
    p.step(1e-3)
    assert p.motor_angles().tolist()[0] == 0.0 and p.motor_angles().tolist()[2] == 0.0
    assert p.velocities[1] == pytest.approx(0.001 / 0.5e-4 * 1e-3)
    assert p.inject("wheel_blocked", "a", False)
    p.step(1e-3)
    assert p.velocities[0] > 0


def test_linear_sensors():
    p = InertiaPlant(None, RNG, {"n_motors": 2, "initial_angles": [1.0, 2.0],
                                 "sensors": {"calipers": {"motors": [1, 0], "gain": [0.1, 0.2], "offset": [0.5, 0.6]}}})
    assert p.sensors()["calipers"].tolist() == pytest.approx([0.5 + 0.1 * 2.0, 0.6 + 0.2 * 1.0])


@pytest.mark.parametrize("params, words", [
    ({}, "n_motors is missing"),
    ({"n_motors": 2, "inertia": [1.0, 2.0, 3.0]}, "inertia has 3 entries, n_motors is 2"),
    ({"n_motors": 1, "inertia": -1.0}, "inertia must be positive"),
    ({"n_motors": 1, "sensors": {"s": {"gain": [1.0], "motors": [4]}}}, "sensor s"),
])
def test_bad_parameters_are_refused_clearly(params, words):
    with pytest.raises(PlantError) as e:
        InertiaPlant(None, RNG, params)
    assert words in str(e.value)


def test_parameters_from_a_file_with_overrides(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text("n_motors: 2\ninertia: 0.5\n")
    p = InertiaPlant(str(f), RNG, {"inertia": [1.0, 2.0]})
    assert p.inertia.tolist() == [1.0, 2.0]


def test_an_unimportable_class_falls_back_to_the_stand_in_with_a_warning(caplog):
    caplog.set_level(logging.WARNING, logger="deployer")
    plant, note = build_plant("torso", "sergio.models.nothing_here:Torso", "x.yaml", None, {"n_motors": 2}, RNG)
    assert isinstance(plant, InertiaPlant) and plant.n_motors == 2
    assert "fallback for sergio.models.nothing_here:Torso" in note
    assert any("cannot import sergio.models.nothing_here:Torso" in r.getMessage() for r in caplog.records)
    with pytest.raises(PlantError) as e:
        build_plant("torso", "nope:Torso", None, None, None, RNG)
    assert "no fallback" in str(e.value)


def test_a_failing_constructor_is_an_error_not_a_fallback(tmp_path, monkeypatch):
    mod = types.ModuleType("broken_plant_mod")

    class Broken:
        def __init__(self, params_path, rng, overrides=None):
            raise ValueError("mass must be positive")
    mod.Broken = Broken
    monkeypatch.setitem(sys.modules, "broken_plant_mod", mod)
    with pytest.raises(PlantError) as e:
        build_plant("base", "broken_plant_mod:Broken", None, None, {"n_motors": 1}, RNG)
    assert "mass must be positive" in str(e.value) and "broken_plant_mod:Broken" in str(e.value)
    with pytest.raises(PlantError) as e:
        build_plant("base", "broken_plant_mod:Broken", str(tmp_path / "missing.yaml"), None, None, RNG)
    assert "missing.yaml does not exist" in str(e.value)
    with pytest.raises(PlantError) as e:
        build_plant("base", "no_colon", None, None, None, RNG)
    assert "module:Class" in str(e.value)


def test_the_interface_is_checked():
    class Half:
        n_motors = 2

        def step(self, dt):
            pass
    with pytest.raises(PlantError) as e:
        check_plant("base", Half())
    assert "set_motor_torques" in str(e.value) and "motor_angles" in str(e.value)
