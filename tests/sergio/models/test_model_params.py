"""The parameter loader of sergio.models: files, dotted overrides, errors that name the key."""
from pathlib import Path

import numpy as np
import pytest

from sergio.models import MecanumBase, ParameterError, Torso, load_params
from sergio.models.params import PARAMS_DIR


@pytest.mark.parametrize("name", ["base.yaml", "torso.yaml"])
def test_every_parameter_has_value_unit_and_source(name):
    p = load_params(None, name)
    assert len(p) > 10
    for key in p:
        assert p.unit(key).strip(), key
        assert len(p.source(key)) > 5, key
        assert isinstance(p[key], (float, np.ndarray, str, bool)), key
    assert p.path == str(PARAMS_DIR / name)


def test_values_come_back_as_plain_floats_and_fresh_arrays():
    p = load_params(None, "torso.yaml")
    assert type(p["drive.lead"]) is float
    a = p["endstops.min"]
    assert a.dtype == float and a.tolist() == [0.251, 0.357]
    a[0] = 99.0
    assert p["endstops.min"][0] == 0.251  # a model cannot change the shared values


def test_overrides_replace_numbers_arrays_strings_and_parse_text():
    p = load_params(None, "base.yaml", {"drive.stiffness": 20, "initial.pose": [1, 2, 0.5],
                                        "config": "air", "platform.mass": "70.5"})
    assert p["drive.stiffness"] == 20.0
    assert p["initial.pose"].tolist() == [1.0, 2.0, 0.5]
    assert p["config"] == "air"
    assert p["platform.mass"] == 70.5
    assert "override" in p.source("drive.stiffness")
    assert load_params(None, "base.yaml", {"integration.max_substep": "1e-3"})["integration.max_substep"] == 1e-3
    q = load_params(None, "torso.yaml", {"endstops.min": "[0.26, 1e-1]", "drive.gear_ratio": 8.75})
    assert q["endstops.min"].tolist() == [0.26, 0.1]
    q = load_params(None, "torso.yaml", {"endstops.min": "[0.26, 0.36]", "drive.gear_ratio": 8.75})
    assert q["endstops.min"].tolist() == [0.26, 0.36]
    assert q["drive.gear_ratio"].tolist() == [8.75, 8.75]   # one number fills the vector


def test_unknown_override_fails_naming_it_and_close_matches():
    with pytest.raises(ParameterError, match=r"unknown parameter 'drive\.stifness'.*drive\.stiffness"):
        load_params(None, "base.yaml", {"drive.stifness": 1.0})
    with pytest.raises(ParameterError, match=r"'stiffness'.*drive\.stiffness"):
        load_params(None, "base.yaml", {"stiffness": 1.0})


@pytest.mark.parametrize("key,value,match", [
    ("config", "moon", "not one of floor, air"),
    ("initial.pose", [1.0, 2.0], "expected 3 values"),
    ("platform.mass", [1.0, 2.0], "expected one number"),
    ("platform.mass", "heavy", "not a number"),
    ("platform.mass", float("nan"), "not finite"),
])
def test_bad_override_values_fail_naming_the_key(key, value, match):
    with pytest.raises(ParameterError, match=match) as err:
        load_params(None, "base.yaml", {key: value})
    assert key in str(err.value)


def test_numbers_written_without_a_dot_are_numbers(tmp_path: Path):
    f = tmp_path / "p.yaml"
    f.write_text("a: {value: 1e-3, unit: s, source: test}\nb: {value: [2e-3, 1], unit: s, source: test}\n")
    p = load_params(f, "unused.yaml")
    assert p["a"] == 1e-3 and p["b"].tolist() == [2e-3, 1.0]


def test_malformed_file_fails_naming_file_and_entry(tmp_path: Path):
    f = tmp_path / "bad.yaml"
    f.write_text("drive:\n  stiffness: {value: 1.0, unit: Nm/rad}\n")
    with pytest.raises(ParameterError, match=r"bad\.yaml.*drive\.stiffness.*source"):
        load_params(f, "base.yaml")
    with pytest.raises(ParameterError, match="cannot read"):
        load_params(tmp_path / "missing.yaml", "base.yaml")


def test_plants_take_overrides_and_reject_unknown_keys():
    assert MecanumBase(None, np.random.default_rng(1), {"config": "air"}).air
    assert Torso(None, np.random.default_rng(1), {"model": "design"}).model == "design"
    with pytest.raises(ParameterError, match="platfrom.mass"):
        MecanumBase(None, np.random.default_rng(1), {"platfrom.mass": 1.0})
    with pytest.raises(ParameterError, match="modle"):
        Torso(None, np.random.default_rng(1), {"modle": "design"})


def test_plants_load_an_explicit_parameter_file():
    base = MecanumBase(str(PARAMS_DIR / "base.yaml"), np.random.default_rng(0))
    torso = Torso(str(PARAMS_DIR / "torso.yaml"), np.random.default_rng(0))
    assert base.n_motors == 4 and torso.n_motors == 2


def test_physically_impossible_values_are_refused():
    with pytest.raises(ValueError, match="platform.mass"):
        MecanumBase(overrides={"platform.mass": 0.0})
    with pytest.raises(ValueError, match="half_wheelbase"):
        MecanumBase(overrides={"kinematics.half_wheelbase": 0.6})
    with pytest.raises(ValueError, match="initial.spindle_lengths"):
        Torso(overrides={"initial.spindle_lengths": [0.2, 0.4]})
    with pytest.raises(ValueError, match="friction levels"):
        Torso(overrides={"identified.direction": [0.0, 0.05]})
