"""The MODEL.yaml schema: loading, checking, normalising and writing back."""

import math

import pytest

from analysis.errors import InputError
from validate.model import EffortModel, load_model, model_from_mapping


def test_absent_terms_are_zero():
    model = model_from_mapping({"inertia": 2, "gravity": {"amplitude": 3.0, "phase": 0.5}})
    assert model.inertia == 2.0 and model.coulomb == 0.0 and model.delay == 0.0
    assert model.gravity_amplitude == 3.0 and model.gravity_phase == 0.5


def test_negative_amplitude_is_normalised():
    model = model_from_mapping({"gravity": {"amplitude": -2.0, "phase": 0.0}})
    assert model.gravity_amplitude == pytest.approx(2.0)
    assert abs(model.gravity_phase) == pytest.approx(math.pi)


def test_round_trip_keeps_nominal_keys_and_adds_terms():
    model = EffortModel(inertia=0.1, coulomb=0.0, ripple_amplitude=0.2, ripple_period=0.5,
                        ripple_phase=1.0, delay=0.01)
    mapping = model.to_mapping(keep=frozenset({"coulomb", "gravity"}))
    assert mapping == {
        "inertia": 0.1, "coulomb": 0.0, "gravity": {"amplitude": 0.0, "phase": 0.0},
        "ripple": {"amplitude": 0.2, "period": 0.5, "phase": 1.0}, "delay": 0.01,
    }
    assert model_from_mapping(mapping) == model


@pytest.mark.parametrize("data, message", [
    ({"inertai": 1}, "unknown model term 'inertai'"),
    ({"gravity": {"amp": 1}}, "unknown key gravity.amp"),
    ({"gravity": 1.0}, "gravity must be a mapping"),
    ({"coulomb": "big"}, "coulomb must be a finite number"),
    ({"coulomb": True}, "coulomb must be a finite number"),
    ({"ripple": {"amplitude": 1.0}}, "ripple.period must be positive"),
    ([1, 2], "expected a mapping of model terms"),
])
def test_bad_model(data, message):
    with pytest.raises(InputError, match=message):
        model_from_mapping(data)


def test_bad_yaml_file(tmp_path):
    path = tmp_path / "model.yaml"
    path.write_text("inertia: [1,\n")
    with pytest.raises(InputError, match=r"bad YAML at line \d+"):
        load_model(path)
    with pytest.raises(InputError, match="cannot read"):
        load_model(tmp_path / "absent.yaml")


def test_empty_yaml_is_the_zero_model(tmp_path):
    path = tmp_path / "model.yaml"
    path.write_text("# nothing\n")
    assert load_model(path) == EffortModel()
