"""Property tests: data from a truth model with hidden effects; the tool must name and size them.

Hypothesis chooses which knobs (effect sizes, phases, periods, noise seed)
within the identifiable ranges of validate.synthetic. Examples are
derandomised so that CI runs the same cases every time; set
VALIDATE_EXPLORE=1 to let hypothesis search freely with more examples.
"""

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from validate.axis import diagnose_axis
from validate.model import EffortModel
from validate.synthetic import EFFECTS, NOISE, generate, make_case, parameter_errors, within_tolerance

EXPLORE = bool(os.environ.get("VALIDATE_EXPLORE"))
SETTINGS = settings(max_examples=25 if EXPLORE else 3, deadline=None, derandomize=not EXPLORE,
                    suppress_health_check=[HealthCheck.too_slow], database=None)


def knobs(count: int):
    return st.lists(st.floats(0.0, 1.0), min_size=count, max_size=count)


def diagnose(case, seed):
    report, _, _ = diagnose_axis(generate(case.truth, seed=seed), case.nominal)
    return report


def finding(report, cause):
    return next((f for f in report["findings"] if f["cause"] == cause), None)


@pytest.mark.parametrize("cause", sorted(EFFECTS))
@SETTINGS
@given(data=st.data(), seed=st.integers(0, 10_000))
def test_one_hidden_effect_is_named_and_sized(cause, data, seed):
    case = make_case({cause: data.draw(knobs(EFFECTS[cause][0]), label="knobs")})
    report = diagnose(case, seed)
    names = [f["cause"] for f in report["findings"]]
    assert names and names[0] == cause, names
    found = report["findings"][0]
    errors = parameter_errors(found["parameters"], case.expected(cause))
    assert within_tolerance(found["parameters"], case.expected(cause)), errors
    assert report["validation"]["gain"] > 0.0
    assert 0.0 < found["gain"] <= 1.0
    assert found["evidence"]["holdout_gain"] > 0.0


PAIRS = [
    ("gravity_error", "coulomb_friction"),
    ("offset", "time_delay"),
    ("viscous_friction", "position_ripple"),
    ("load_proportional_friction", "inertia_error"),
    ("asymmetric_friction", "gravity_error"),
    ("gravity_error", "load_proportional_friction"),
]


@pytest.mark.parametrize("first, second", PAIRS)
@settings(SETTINGS, max_examples=8 if EXPLORE else 1)
@given(data=st.data(), seed=st.integers(0, 10_000))
def test_two_hidden_effects_are_found_one_after_another(first, second, data, seed):
    case = make_case({
        first: data.draw(knobs(EFFECTS[first][0]), label=first),
        second: data.draw(knobs(EFFECTS[second][0]), label=second),
    })
    report = diagnose(case, seed)
    assert {f["cause"] for f in report["findings"]} == {first, second}, report["findings"]
    for cause in (first, second):
        found = finding(report, cause)
        assert within_tolerance(found["parameters"], case.expected(cause)), \
            (cause, parameter_errors(found["parameters"], case.expected(cause)))
    gains = [f["gain"] for f in report["findings"]]
    assert all(g > 0 for g in gains)
    # rms_after falls step by step: each cause explains more of the residual.
    rms = [report["nominal"]["rms"]] + [f["rms_after"] for f in report["findings"]]
    assert all(b < a for a, b in zip(rms, rms[1:]))
    assert report["validation"]["gain"] > 0.0


@settings(SETTINGS, max_examples=10 if EXPLORE else 3)
@given(seed=st.integers(0, 10_000))
def test_no_hidden_effect_no_finding(seed):
    report = diagnose(make_case({}), seed)
    assert report["findings"] == []
    assert report["unexplained"] is False
    assert report["extended_model"] == make_case({}).nominal.to_mapping()


@settings(SETTINGS, max_examples=10 if EXPLORE else 3)
@given(seed=st.integers(0, 10_000), noise=st.floats(NOISE / 10, NOISE * 10))
def test_pure_noise_gives_no_finding(seed, noise):
    zero = EffortModel()
    report, _, _ = diagnose_axis(generate(zero, seed=seed, noise=noise), zero)
    assert report["findings"] == []
    assert report["validation"]["gain"] == pytest.approx(0.0)


def test_extended_model_fed_back_explains_everything():
    case = make_case({"gravity_error": [0.8, 0.2], "position_ripple": [0.5, 0.5, 0.5]})
    data = generate(case.truth, seed=7)
    report, selection, _ = diagnose_axis(data, case.nominal)
    again, _, _ = diagnose_axis(data, selection.extended)
    assert again["findings"] == []


def test_offset_next_to_correct_friction_is_an_offset_not_asymmetric_friction():
    # Nested causes: a constant residual is explained by asymmetric friction too,
    # but with three more parameters; the simplest explanation must win.
    case = make_case({"offset": [0.0, 1.0]})
    report = diagnose(case, 3)
    assert [f["cause"] for f in report["findings"]] == ["offset"]
    assert "asymmetric_friction" in report["findings"][0]["evidence"]["alternatives"]


def test_symmetric_friction_is_coulomb_not_asymmetric():
    case = make_case({"coulomb_friction": [0.3]})
    report = diagnose(case, 4)
    assert [f["cause"] for f in report["findings"]] == ["coulomb_friction"]


def test_held_out_blocks_are_disjoint_from_fit():
    _, selection, states = diagnose_axis(generate(make_case({}).truth, seed=1), make_case({}).nominal)
    assert not np.any(selection.fit_mask & selection.hold_mask)
    assert 0.2 < selection.hold_mask.sum() / (selection.fit_mask.sum() + selection.hold_mask.sum()) < 0.3
