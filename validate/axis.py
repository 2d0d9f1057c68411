"""The axis diagnosis: states, forward selection, validation, and the JSON-ready report."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from validate.basis import predict
from validate.causes import BY_NAME, parameters, signature
from validate.data import AxisData
from validate.comparison import compared_states
from validate.derivatives import States, estimate_states
from analysis.errors import InputError
from validate.fitting import residual
from validate.model import EffortModel
from validate.pruning import StandIns, _free_of, simplify, swap_better
from validate.selection import Selection, full_model_noise, select, split_masks
from validate.separability import confounds, mass_or_amplitude, offset_split, swaps
from validate.statistics import STRUCTURE_RATIO, noise_variance, rms, structure_ratio, test_variance
from validate.uncertainty import Covariance, covariance, interval, parameter_errors

MIN_MOVING_SHARE = 0.05       # of the usable samples
MIN_DIRECTION_SHARE = 0.05    # of the moving samples, for each direction
MIN_USABLE = 50               # samples to fit on (moving, away from reversals)


def check_excitation(states: States, name: str) -> None:
    """Refuse data that cannot tell friction, offset and gravity apart."""
    qd, eps = states.direction_velocity[states.valid], states.eps[states.valid]
    pos, neg = int(np.sum(qd > eps)), int(np.sum(qd < -eps))
    moving = pos + neg
    if moving == 0 or moving < MIN_MOVING_SHARE * qd.size:
        raise InputError(
            f"{name}: too little excitation: the axis moves in only {moving} of {qd.size} usable "
            f"samples; move it (in both directions) to tell the causes apart"
        )
    for count, direction in ((pos, "positive"), (neg, "negative")):
        if count < MIN_DIRECTION_SHARE * moving:
            raise InputError(
                f"{name}: too little excitation: only {100.0 * count / moving:.1f} % of the moving "
                f"samples have {direction} velocity; move the axis in both directions to tell "
                f"friction, offset and gravity apart"
            )
    usable = int(np.sum(states.usable))
    if usable < MIN_USABLE:
        raise InputError(
            f"{name}: too little excitation: only {usable} samples move clear of standstill and "
            f"reversals (at least {MIN_USABLE} are needed); move the axis for longer")


def _check_position(model: EffortModel, states: States, name: str) -> None:
    uses_q = model.gravity_amplitude or model.ripple_amplitude or model.load_friction
    if uses_q and not states.has_position:
        raise InputError(
            f"{name}: the model has position-dependent terms (gravity, ripple or load friction) "
            f"but the data has no position column q"
        )


def prepare_states(data: AxisData, model: EffortModel) -> States:
    """Condition the log and check that it can be diagnosed with ``model``."""
    states = estimate_states(data, inertia=model.inertia, viscous=model.viscous)
    _check_position(model, states, data.name)
    check_excitation(states, data.name)
    return states


def _parts(model: EffortModel, nominal: EffortModel, cov: Covariance) -> dict[str, list[float]]:
    """Per-direction friction's change split into what the simpler causes would be: a Coulomb
    and a viscous change both ways, and the two directions' differences ([value, error])."""
    def total(m: EffortModel, side: str, kind: str) -> float:
        return getattr(m, kind) + getattr(m, f"{kind}_{side}")
    change = {f"{kind}_{side}": total(model, side, kind) - total(nominal, side, kind)
              for kind in ("coulomb", "viscous") for side in ("pos", "neg")}
    out = {}
    for kind in ("coulomb", "viscous"):
        p, n = change[f"{kind}_pos"], change[f"{kind}_neg"]
        both = {f"{kind}_pos": 0.5, f"{kind}_neg": 0.5}
        diff = {f"{kind}_pos": 0.5, f"{kind}_neg": -0.5}
        out[f"{kind}_change"] = [0.5 * (p + n), cov.of(both)]
        out[f"{kind}_direction_difference"] = [0.5 * (p - n), cov.of(diff)]
    return out


_CONTAINED = {"coulomb_change": "coulomb_friction", "viscous_change": "viscous_friction",
              "coulomb_direction_difference": "offset"}
SIGNIFICANT_SIGMAS = 3.0


def _honesty(finding: dict[str, Any], cause_name: str, model: EffortModel, selection: Selection,
             cov: Covariance, swapped: dict[str, dict[str, float]], extra: dict[str, Any],
             tangled: dict[str, dict[str, float]]) -> None:
    """Add the uncertainty fields and what the data cannot tell apart to one finding."""
    cause = BY_NAME[cause_name]
    errors = parameter_errors(cause.reports, model, cov)
    finding["uncertainty"] = errors
    finding["ci95"] = {k: interval(finding["parameters"][k], e) for k, e in errors.items()}
    evidence = finding["evidence"]
    alike = swapped.get(cause_name, {})
    evidence["not_separable_from"] = sorted(alike)
    texts = {name: f"not separable from this data: {name} in its place explains it as well "
                   f"(rms {value:.4g} against {finding['rms_after']:.4g})"
             for name, value in sorted(alike.items())}
    with_ = tangled.get(cause_name, {})
    evidence["confounded_with"] = sorted(with_)
    for name, grows in sorted(with_.items()):
        texts.setdefault(name, f"confounded with {name}: fitted beside it, these parameters' standard "
                               f"errors grow {grows:.0f} times, so this data cannot tell how much of "
                               f"the effect is {name}")
    if texts:
        evidence["separability"] = texts
    if cause_name == "asymmetric_friction":
        parts = _parts(model, selection.nominal, cov)
        evidence["parts"] = parts
        evidence["contains"] = [_CONTAINED[k] for k, (v, e) in parts.items()
                                if k in _CONTAINED and e > 0 and abs(v) > SIGNIFICANT_SIGMAS * e]
    if cause_name == "gravity_error" and extra.get("mass_or_amplitude"):
        evidence["mass_or_amplitude"] = extra["mass_or_amplitude"]
    if cause_name in ("offset", "asymmetric_friction") and extra.get("offset_split"):
        evidence["offset_split"] = extra["offset_split"]


def _findings(selection: Selection, states: States, cov: Covariance,
              swapped: dict[str, dict[str, float]], extra: dict[str, Any],
              tangled: dict[str, dict[str, float]]) -> list[dict[str, Any]]:
    out = []
    for i, step in enumerate(selection.steps):
        trial = step.trial
        later = [s.trial.cause for s in selection.steps[i + 1:]]
        absorbed_by = next((c.name for c in later if set(c.absorbs) & set(trial.cause.frees)), None)
        source = trial.model if absorbed_by else selection.extended
        evidence: dict[str, Any] = {
            "signature": signature(trial.cause, states, step.residual_before,
                                   selection.fit_mask, source),
            "p_value": trial.p,
            "added_parameters": trial.dof,
            "holdout_gain": trial.hold_gain,
            "alternatives": step.alternatives,
        }
        if step.rejected_simpler:
            evidence["gain_over_simpler"] = step.rejected_simpler
        if absorbed_by:
            evidence["absorbed_by"] = absorbed_by
        if step.replaces:
            evidence["replaces"] = step.replaces
        finding = {
            "cause": trial.cause.name,
            "parameters": parameters(trial.cause, source),
            "rms_after": float(np.sqrt(trial.rss / selection.fit_mask.sum())),
            "gain": trial.gain,
            "evidence": evidence,
        }
        if not absorbed_by:
            _honesty(finding, trial.cause.name, source, selection, cov, swapped, extra, tangled)
        out.append(finding)
    return out


def _validation(selection: Selection, states: States, validate_states: States | None) -> dict[str, Any]:
    if validate_states is None:
        target, mask, source = states, selection.hold_mask, "held-out blocks of DATA"
    else:
        target, mask, source = validate_states, validate_states.usable, "validation data"
    nominal = rms((target.u - predict(selection.nominal, target))[mask])
    extended = rms((target.u - predict(selection.extended, target))[mask])
    return {
        "source": source,
        "samples": int(mask.sum()),
        "rms_nominal": nominal,
        "rms_extended": extended,
        "gain": (1.0 - extended / nominal) if nominal > 0 else 0.0,
    }


def _conditioning(states: States) -> list[dict[str, Any]]:
    out = []
    cuts = states.comparison or (None,) * len(states.conditioning)
    for cond, cut in dict.fromkeys(zip(states.conditioning, cuts)):
        out.append({"rate_hz": cond.rate, "cutoff_hz": cond.cutoff, "decimation": cond.step,
                    "motion_band_hz": cond.motion_top, "comparison_hz": cut})
    return out


def diagnose_axis(data: AxisData, nominal: EffortModel, validation: AxisData | None = None,
                  keep_keys: frozenset[str] = frozenset(), hold: float = 0.0,
                  ) -> tuple[dict[str, Any], Selection, States]:
    """Diagnose one axis log against a nominal model; return the report, selection and states.

    ``hold`` [s]: how much the logged effort leads the logged motion before any delay of
    the model's: half a sample for a command held until the next one (data.hold_of). The
    models are compared with it added to their delay, and the report gives delays net of
    it, so the extended model is in the nominal model's own terms (the selection's
    models, as compared, include it)."""
    states = prepare_states(data, nominal)
    validate_states = prepare_states(validation, nominal) if validation is not None else None
    compared = replace(nominal, delay=nominal.delay + hold) if hold else nominal
    report, selection, states = diagnose_states(states, compared, validate_states, keep_keys, data.name)
    report["data"]["hold_s"] = hold
    if hold:
        _net_of_hold(report, selection, hold, keep_keys)
    return report, selection, states


def _net_of_hold(report: dict[str, Any], selection: Selection, hold: float,
                 keep_keys: frozenset[str]) -> None:
    """The report's delays without the hold the models were compared with."""
    for finding in report["findings"]:
        if finding["cause"] != "time_delay":
            continue
        net = finding["parameters"]["delay"] - hold
        finding["parameters"]["delay"] = net
        if "ci95" in finding:
            finding["ci95"]["delay"] = [v - hold for v in finding["ci95"]["delay"]]
        finding["evidence"]["signature"] = (
            f"the model fits best shifted by {net * 1e3:+.3f} ms beyond the held effort's "
            f"{hold * 1e3:.3g} ms: {BY_NAME['time_delay'].summary}")
    extended = selection.extended
    report["extended_model"] = replace(extended, delay=extended.delay - hold).to_mapping(keep=keep_keys)


def diagnose_states(states: States, nominal: EffortModel, validate_states: States | None = None,
                    keep_keys: frozenset[str] = frozenset(), name: str = "data",
                    ) -> tuple[dict[str, Any], Selection, States]:
    """Diagnose already differentiated (and checked) states; the SERGIO modes enter here."""
    fit_mask, hold_mask = split_masks(states)
    if any(c.filtered for c in states.conditioning):
        noise, richest = full_model_noise(states, nominal, fit_mask)
        # the level is read before the comparison band: the band keeps the low frequencies
        states = compared_states(replace(states, test_noise=noise), richest, nominal.inertia,
                                 nominal.viscous)
    selection = simplify(states, select(states, nominal, fit_mask, hold_mask))
    stand = None
    for _ in range(3):
        # a simpler set can leave room for a cause the richer one had soaked up, and a
        # finding can stand for another that explains the data better: look again
        stand = StandIns(states, selection)
        swapped_set = swap_better(states, selection, stand)
        if swapped_set is not None:
            selection = simplify(states, swapped_set)
        more = select(states, nominal, fit_mask, hold_mask, start=selection)
        if len(more.steps) == len(selection.steps) and swapped_set is None:
            break
        selection = simplify(states, more)
    before = residual(nominal, states)
    after = residual(selection.extended, states)
    ratio = structure_ratio(after, states, fit_mask)
    free = _free_of([step.trial.cause for step in selection.steps])
    cov = covariance(states, selection.extended, free, fit_mask, test_variance(after, states, fit_mask))
    swapped = swaps(states, selection, stand) if selection.steps else {}
    extra: dict[str, Any] = {"mass_or_amplitude": mass_or_amplitude(states, selection)}
    if {"offset", "asymmetric_friction"} & {step.trial.cause.name for step in selection.steps}:
        extra["offset_split"] = offset_split(states, selection)
    report = {
        "data": {
            "name": name,
            "samples": int(sum(s.stop - s.start for s in states.raw_segments) or states.n),
            "fit_samples": int(fit_mask.sum()),
            "holdout_samples": int(hold_mask.sum()),
            "segments": len(states.segments),
            "savgol_windows": sorted({w for w in states.windows if w > 0}),
            "conditioning": _conditioning(states),
            "noise_rms": float(np.sqrt(noise_variance(after, states, fit_mask))),
        },
        "nominal": {
            "rms": rms(before[fit_mask]),
            "relative_error": rms(before[fit_mask]) / max(rms(states.u[fit_mask]), 1e-300),
        },
        "findings": _findings(selection, states, cov, swapped, extra,
                              confounds(states, selection) if selection.steps else {}),
        "extended_model": selection.extended.to_mapping(keep=keep_keys),
        "validation": _validation(selection, states, validate_states),
        "unexplained": bool(ratio > STRUCTURE_RATIO),
        "residual_structure_ratio": ratio,
        "not_tried": dict(selection.not_tried),
    }
    return report, selection, states
