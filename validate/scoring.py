"""Was a hidden effect found? The hit criteria of the benchmark and the tests.

A hidden cause is *named* when a finding has its name, when a richer finding
contains it (per-direction friction's significant Coulomb or viscous change
both ways, the report's ``contains``), or when a finding of a cause it cannot
be told from on that data (``not_separable_from``) stands for it. It is *sized* when the correction the
tool made (its total minus the nominal value) is within 20 % of the true
correction; gravity phase within 0.02 rad, ripple phase within 0.2 rad,
delay within 2 samples. Friction that depends on the direction (Coulomb,
viscous, offset, per-direction friction) is compared as what the data can
tell: the extended model's effort per direction of motion, Coulomb level and
slope, whichever terms carry it (an offset and an equal shift of both
directions' Coulomb levels are the same function while moving).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

from validate.family import Case, Effect
from validate.model import EffortModel, model_from_mapping

RELATIVE = 0.2
GRAVITY_PHASE = 0.02      # [rad]
RIPPLE_PHASE = 0.2        # [rad]
DELAY_SAMPLES = 2.0
DIRECTIONAL = ("coulomb_friction", "viscous_friction", "offset", "asymmetric_friction")


@dataclass(frozen=True)
class Score:
    """The outcome for one hidden effect."""

    cause: str
    named: bool
    sized: bool
    errors: dict[str, float]           # error / tolerance per parameter (<= 1 passes)
    holdout_gain: float | None         # of the finding that named it

    @property
    def hit(self) -> bool:
        """Named and sized."""
        return self.named and self.sized


def directional(model: EffortModel) -> dict[str, float]:
    """Friction per direction as the moving data sees it: Coulomb level (offset included)
    and viscous slope, positive and negative."""
    return {"pos_level": model.coulomb + model.coulomb_pos + model.offset,
            "neg_level": model.coulomb + model.coulomb_neg - model.offset,
            "pos_slope": model.viscous + model.viscous_pos,
            "neg_slope": model.viscous + model.viscous_neg}


def _finding_for(report: Mapping[str, Any], cause: str) -> dict[str, Any] | None:
    for finding in report["findings"]:
        if finding["cause"] == cause:
            return finding
    for key in ("contains", "not_separable_from"):
        for finding in report["findings"]:
            if cause in finding.get("evidence", {}).get(key, ()):
                return finding
    return None


def _directional_errors(effect_truth: EffortModel, nominal: EffortModel, extended: EffortModel,
                        speed: float) -> dict[str, float]:
    true, nom, est = directional(effect_truth), directional(nominal), directional(extended)
    change = {k: true[k] - nom[k] for k in true}
    scale = max(abs(change["pos_level"] + change["pos_slope"] * speed),
                abs(change["neg_level"] + change["neg_slope"] * speed), 1e-300)
    out = {}
    for key in true:
        weight = speed if key.endswith("slope") else 1.0
        out[key] = abs((est[key] - nom[key]) - change[key]) * weight / (RELATIVE * scale)
    return out


def score_effect(effect: Effect, case: Case, report: Mapping[str, Any]) -> Score:
    """Score one hidden effect of ``case`` against a diagnosis ``report``."""
    finding = _finding_for(report, effect.cause)
    named = finding is not None
    extended = model_from_mapping(report["extended_model"], "extended_model")
    errors: dict[str, float] = {}
    if named and effect.cause in DIRECTIONAL:
        speed = float(case.meta.get("rms_speed", 1.0))
        # two directional effects at once are judged on their sum: one function while moving
        errors = _directional_errors(case.truth, case.nominal, extended, speed)
    elif named:
        params = finding["parameters"] if finding["cause"] == effect.cause else {}
        for name, true in effect.truth.items():
            est = params.get(name, effect.nominal.get(name, 0.0))
            if name == "gravity.phase":
                errors[name] = abs(math.remainder(est - true, 2 * math.pi)) / GRAVITY_PHASE
            elif name == "ripple.phase":
                errors[name] = abs(math.remainder(est - true, 2 * math.pi)) / RIPPLE_PHASE
            elif name == "delay":
                errors[name] = abs(est - true) * case.meta["rate"] / DELAY_SAMPLES
            else:
                change = true - effect.nominal.get(name, 0.0)
                if abs(change) <= 1e-12 * max(abs(true), 1e-300):
                    # unchanged here (a gravity error of the angle only): judged on the scale
                    # of the other parameter's change
                    continue
                errors[name] = abs((est - effect.nominal.get(name, 0.0)) - change) / (
                    RELATIVE * abs(change))
        if effect.cause == "gravity_error" and "gravity.amplitude" not in errors:
            nom_a = effect.nominal["gravity.amplitude"]
            est_a = params.get("gravity.amplitude", nom_a)
            # an angle error of phi changes the effort by about amplitude * phi
            phi = abs(math.remainder(effect.truth["gravity.phase"] - effect.nominal["gravity.phase"],
                                     2 * math.pi))
            errors["gravity.amplitude"] = abs(est_a - nom_a) / (RELATIVE * max(phi, 1e-9) * nom_a)
    sized = named and all(v <= 1.0 for v in errors.values())
    hold = finding["evidence"].get("holdout_gain") if named else None
    return Score(effect.cause, named, sized, errors, hold)


def extra_findings(case: Case, report: Mapping[str, Any]) -> list[str]:
    """Findings that name no hidden cause (and stand for none)."""
    hidden = set(case.causes)
    allowed = set(hidden)
    if hidden & set(DIRECTIONAL):
        allowed |= set(DIRECTIONAL)   # the same function while moving (see directional)
    if any(e.cause == "gravity_error" and e.kind == "mass" for e in case.effects):
        allowed.add("inertia_error")  # a mass error changes the inertia too
    out = []
    for finding in report["findings"]:
        names = {finding["cause"], *finding.get("evidence", {}).get("not_separable_from", ())}
        if not names & allowed:
            out.append(finding["cause"])
    return out
