"""The axis diagnosis: states, forward selection, validation, and the JSON-ready report."""

from __future__ import annotations

from typing import Any

import numpy as np

from validate.basis import predict
from validate.causes import parameters, signature
from validate.data import AxisData
from validate.derivatives import States, estimate_states
from analysis.errors import InputError
from validate.fitting import residual
from validate.model import EffortModel
from validate.pruning import simplify
from validate.selection import Selection, select, split_masks
from validate.statistics import STRUCTURE_RATIO, noise_variance, rms, structure_ratio

MIN_MOVING_SHARE = 0.05       # of the usable samples
MIN_DIRECTION_SHARE = 0.05    # of the moving samples, for each direction


def check_excitation(states: States, name: str) -> None:
    """Refuse data that cannot tell friction, offset and gravity apart."""
    qd, eps = states.direction_velocity[states.valid], states.eps[states.valid]
    pos, neg = int(np.sum(qd > eps)), int(np.sum(qd < -eps))
    moving = pos + neg
    if moving < MIN_MOVING_SHARE * qd.size:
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


def _check_position(model: EffortModel, states: States, name: str) -> None:
    uses_q = model.gravity_amplitude or model.ripple_amplitude or model.load_friction
    if uses_q and not states.has_position:
        raise InputError(
            f"{name}: the model has position-dependent terms (gravity, ripple or load friction) "
            f"but the data has no position column q"
        )


def prepare_states(data: AxisData, model: EffortModel) -> States:
    """Differentiate the log and check that it can be diagnosed with ``model``."""
    states = estimate_states(data)
    _check_position(model, states, data.name)
    check_excitation(states, data.name)
    return states


def _findings(selection: Selection, states: States) -> list[dict[str, Any]]:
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
        out.append({
            "cause": trial.cause.name,
            "parameters": parameters(trial.cause, source),
            "rms_after": float(np.sqrt(trial.rss / selection.fit_mask.sum())),
            "gain": trial.gain,
            "evidence": evidence,
        })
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


def diagnose_axis(data: AxisData, nominal: EffortModel, validation: AxisData | None = None,
                  keep_keys: frozenset[str] = frozenset()) -> tuple[dict[str, Any], Selection, States]:
    """Diagnose one axis log against a nominal model; return the report, selection and states."""
    states = prepare_states(data, nominal)
    validate_states = prepare_states(validation, nominal) if validation is not None else None
    return diagnose_states(states, nominal, validate_states, keep_keys, data.name)


def diagnose_states(states: States, nominal: EffortModel, validate_states: States | None = None,
                    keep_keys: frozenset[str] = frozenset(), name: str = "data",
                    ) -> tuple[dict[str, Any], Selection, States]:
    """Diagnose already differentiated (and checked) states; the SERGIO modes enter here."""
    fit_mask, hold_mask = split_masks(states)
    selection = simplify(states, select(states, nominal, fit_mask, hold_mask))
    before = residual(nominal, states)
    after = residual(selection.extended, states)
    ratio = structure_ratio(after, states, fit_mask)
    report = {
        "data": {
            "name": name,
            "samples": int(states.n),
            "fit_samples": int(fit_mask.sum()),
            "holdout_samples": int(hold_mask.sum()),
            "segments": len(states.segments),
            "savgol_windows": sorted(set(states.windows)),
            "noise_rms": float(np.sqrt(noise_variance(after, states, fit_mask))),
        },
        "nominal": {
            "rms": rms(before[fit_mask]),
            "relative_error": rms(before[fit_mask]) / max(rms(states.u[fit_mask]), 1e-300),
        },
        "findings": _findings(selection, states),
        "extended_model": selection.extended.to_mapping(keep=keep_keys),
        "validation": _validation(selection, states, validate_states),
        "unexplained": bool(ratio > STRUCTURE_RATIO),
        "residual_structure_ratio": ratio,
        "not_tried": dict(selection.not_tried),
    }
    return report, selection, states
