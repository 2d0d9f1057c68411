"""Property tests: closed-loop logs hiding effects (validate/family.py); the tool must name and
size them, and find nothing where nothing is hidden.

Hypothesis chooses the case seeds (plant, controller, rate, encoder, noise, trajectory,
effect sizes of 10-50 % of the dominant effort term); the logs are 10 s long (the shortest of the family) to keep the
suite fast (the benchmark's are 10-20 s). Examples are derandomised so that CI runs the
same cases every time; VALIDATE_EXPLORE=1 lets hypothesis search freely with more examples.
"""

import os
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from budget import examples

from validate.axis import diagnose_axis
from validate.family import CAUSES, TUNING, draw_case
from validate.scoring import extra_findings, score_effect

EXPLORE = bool(os.environ.get("VALIDATE_EXPLORE"))
SETTINGS = settings(max_examples=examples(20 if EXPLORE else 1), deadline=None, derandomize=not EXPLORE,
                    suppress_health_check=[HealthCheck.too_slow], database=None,
                    phases=(Phase.explicit, Phase.generate))   # a case takes seconds: no shrinking
FAMILY = replace(TUNING, duration=(10.0, 10.0), magnitude=(0.1, 0.5))
SEEDS = st.integers(0, 10**6)


def diagnose(case):
    report, _, _ = diagnose_axis(case.data, case.nominal)
    return report


@pytest.mark.parametrize("cause", CAUSES)
@SETTINGS
@given(seed=SEEDS)
def test_one_hidden_effect_is_named_and_sized(cause, seed):
    case = draw_case(FAMILY, seed, (cause,))
    report = diagnose(case)
    score = score_effect(case.effects[0], case, report)
    assert score.hit, (case.meta, score, [(f["cause"], f["parameters"]) for f in report["findings"]])
    assert extra_findings(case, report) == []
    assert score.holdout_gain > 0.2
    finding = report["findings"][0]
    assert set(finding["uncertainty"]) == set(finding["parameters"])
    assert all(lo <= finding["parameters"][k] <= hi for k, (lo, hi) in finding["ci95"].items())


PAIRS = [
    ("gravity_error", "coulomb_friction"),
    ("offset", "time_delay"),
    ("viscous_friction", "position_ripple"),
    ("load_proportional_friction", "inertia_error"),
    # a known miss (issue 13): on a trapezoid over a small range of positions, the
    # difference of the Coulomb levels (an offset while moving) is taken by a centre-of-mass
    # angle, and the report does not yet call the two not separable
    pytest.param("asymmetric_friction", "gravity_error",
                 marks=pytest.mark.xfail(strict=True, reason="issue 13: offset-like friction "
                                         "absorbed by a gravity phase, not named as confounded")),
    ("coulomb_friction", "viscous_friction"),
]


def test_an_effect_absorbed_by_another_finding_is_named_as_its_confound():
    # the known miss of PAIRS: the per-direction friction's offset while moving went into
    # the gravity term; the report must say the gravity finding is confounded with it
    case = draw_case(FAMILY, 0, ("asymmetric_friction", "gravity_error"))
    report = diagnose(case)
    scores = {e.cause: score_effect(e, case, report) for e in case.effects}
    if all(s.hit for s in scores.values()):
        return
    missed = [c for c, s in scores.items() if not s.named]
    assert missed == ["asymmetric_friction"]
    gravity = next(f for f in report["findings"] if f["cause"] == "gravity_error")
    assert "asymmetric_friction" in gravity["evidence"]["confounded_with"]
    assert "cannot tell how much" in gravity["evidence"]["separability"]["asymmetric_friction"]


@pytest.mark.parametrize("first, second", PAIRS)
@SETTINGS
@given(seed=SEEDS)
def test_two_hidden_effects_are_both_found(first, second, seed):
    case = draw_case(FAMILY, seed, (first, second))
    report = diagnose(case)
    scores = [score_effect(e, case, report) for e in case.effects]
    assert all(s.hit for s in scores), (scores, [(f["cause"], f["parameters"]) for f in report["findings"]])
    rms = [report["nominal"]["rms"]] + [f["rms_after"] for f in report["findings"]]
    assert all(b < a for a, b in zip(rms, rms[1:]))      # each finding explains more
    assert report["validation"]["gain"] > 0.2


@settings(SETTINGS, max_examples=examples(10 if EXPLORE else 3))
@given(seed=SEEDS)
def test_no_hidden_effect_no_finding(seed):
    case = draw_case(FAMILY, seed, ())
    report = diagnose(case)
    assert report["findings"] == []
    assert report["unexplained"] is False
    assert report["extended_model"] == case.nominal.to_mapping()


def test_symmetric_friction_changes_are_coulomb_and_viscous_not_per_direction_friction():
    # per-direction friction (4 parameters) fits a Coulomb and a viscous change (2) as well
    case = draw_case(FAMILY, 3, ("coulomb_friction", "viscous_friction"))
    names = [f["cause"] for f in diagnose(case)["findings"]]
    assert sorted(names) == ["coulomb_friction", "viscous_friction"], names


def test_the_extended_model_fed_back_explains_everything():
    case = draw_case(FAMILY, 11, ("gravity_error", "position_ripple"))
    report, selection, _ = diagnose_axis(case.data, case.nominal)
    again, _, _ = diagnose_axis(case.data, selection.extended)
    assert again["findings"] == []


def test_held_out_blocks_are_disjoint_from_the_fit():
    case = draw_case(FAMILY, 1, ())
    _, selection, _ = diagnose_axis(case.data, case.nominal)
    assert not np.any(selection.fit_mask & selection.hold_mask)
    share = selection.hold_mask.sum() / (selection.fit_mask.sum() + selection.hold_mask.sum())
    assert 0.2 < share < 0.3
