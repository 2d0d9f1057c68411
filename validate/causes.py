"""The candidate causes of a model discrepancy: what each frees, when it applies, what it reports."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from validate.derivatives import States
from validate.model import EffortModel


@dataclass(frozen=True)
class Cause:
    """A candidate cause: coefficients it frees, ones it folds in, and the reported parameters."""

    name: str
    frees: tuple[str, ...]
    reports: tuple[str, ...]
    absorbs: tuple[str, ...] = ()
    needs_position: bool = False
    summary: str = ""


CAUSES: tuple[Cause, ...] = (
    Cause("coulomb_friction", ("coulomb",), ("coulomb",),
          summary="friction of constant size opposing the motion, the same both ways"),
    Cause("viscous_friction", ("viscous",), ("viscous",),
          summary="friction proportional to velocity"),
    Cause("offset", ("offset",), ("offset",),
          summary="a constant effort, whatever the direction or position"),
    Cause("asymmetric_friction", ("coulomb_pos", "coulomb_neg", "viscous_pos", "viscous_neg"),
          ("coulomb_pos", "coulomb_neg", "viscous_pos", "viscous_neg"),
          absorbs=("coulomb", "viscous"),
          summary="friction with different coefficients for positive and negative velocity"),
    Cause("load_proportional_friction", ("load_friction",), ("load_friction",), needs_position=True,
          summary="friction proportional to the gravity load (thesis eq. 3.44)"),
    Cause("gravity_error", ("grav_a", "grav_b"), ("gravity.amplitude", "gravity.phase"),
          needs_position=True, summary="a mass or centre-of-mass error in the gravity term"),
    Cause("inertia_error", ("inertia",), ("inertia",), summary="a wrong inertia"),
    Cause("time_delay", ("delay",), ("delay",),
          summary="effort and motion shifted in time (u(t) matches the model at t + delay)"),
    Cause("position_ripple", ("ripple_s", "ripple_c", "ripple_period"),
          ("ripple.amplitude", "ripple.period", "ripple.phase"), needs_position=True,
          summary="an effort periodic in position (screw pitch, cogging)"),
)

BY_NAME: dict[str, Cause] = {cause.name: cause for cause in CAUSES}

#: Causes a richer one contains: per-direction friction is, while moving, a Coulomb change,
#: a viscous change and an offset (its Coulomb levels' difference) at once.
NESTED: dict[str, tuple[str, ...]] = {
    "asymmetric_friction": ("coulomb_friction", "viscous_friction", "offset"),
}

_FIELD = {"gravity.amplitude": "gravity_amplitude", "gravity.phase": "gravity_phase",
          "ripple.amplitude": "ripple_amplitude", "ripple.period": "ripple_period",
          "ripple.phase": "ripple_phase"}


def unavailable(cause: Cause, states: States, model: EffortModel, found: set[str]) -> str | None:
    """Return why ``cause`` cannot be tried now, or None if it can."""
    if cause.name in found:
        return "already found"
    if cause.needs_position and not states.has_position:
        return "needs a position column"
    if cause.name in ("coulomb_friction", "viscous_friction") and (
        "asymmetric_friction" in found or model.has_direction_terms()
    ):
        return "friction is modelled per direction"
    if cause.name == "load_proportional_friction" and model.gravity_amplitude == 0.0:
        return "the model has no gravity load"
    if cause.name == "inertia_error" and not np.any(states.qdd[states.valid]):
        return "no acceleration in the data"
    return None


def prepare(cause: Cause, model: EffortModel) -> EffortModel:
    """Return the starting model for ``cause``: absorbed terms folded into the freed ones."""
    if not cause.absorbs:
        return model
    # The per-direction totals start from the symmetric values they replace.
    return replace(
        model,
        coulomb_pos=model.coulomb_pos + model.coulomb, coulomb_neg=model.coulomb_neg + model.coulomb,
        viscous_pos=model.viscous_pos + model.viscous, viscous_neg=model.viscous_neg + model.viscous,
        coulomb=0.0, viscous=0.0,
    )


def added_parameters(cause: Cause, free: frozenset[str]) -> int:
    """Degrees of freedom the cause adds to the already free coefficients."""
    return len(set(cause.frees) - free) - len(set(cause.absorbs) & free)


def parameters(cause: Cause, model: EffortModel) -> dict[str, float]:
    """The reported parameters: the extended model's total values."""
    return {name: float(getattr(model, _FIELD.get(name, name))) for name in cause.reports}


def signature(cause: Cause, states: States, before: np.ndarray, mask: np.ndarray,
              model: EffortModel) -> str:
    """Describe in one sentence what in the residual points at ``cause``."""
    qd, r = states.direction_velocity[mask], before[mask]
    eps = states.eps[mask]
    pos, neg = qd > eps, qd < -eps
    mean_pos = float(r[pos].mean()) if pos.any() else 0.0
    mean_neg = float(r[neg].mean()) if neg.any() else 0.0
    name = cause.name
    if name in ("coulomb_friction", "asymmetric_friction", "offset"):
        return (f"mean residual {mean_pos:+.4g} while moving positive and {mean_neg:+.4g} while "
                f"moving negative: {cause.summary}")
    if name == "viscous_friction":
        slope = float(np.polyfit(qd, r, 1)[0]) if qd.size > 2 else 0.0
        return f"residual grows with velocity ({slope:+.4g} per unit velocity): {cause.summary}"
    if name == "gravity_error":
        return (f"residual follows cos(q + phase); corrected gravity amplitude "
                f"{model.gravity_amplitude:.4g}, phase {model.gravity_phase:+.4f} rad: {cause.summary}")
    if name == "time_delay":
        return f"the model fits best shifted by {model.delay * 1e3:+.3f} ms: {cause.summary}"
    if name == "position_ripple":
        return (f"residual repeats every {model.ripple_period:.5g} in position "
                f"(amplitude {model.ripple_amplitude:.4g}): {cause.summary}")
    if name == "load_proportional_friction":
        return (f"friction grows with the gravity load (load_friction = {model.load_friction:.4g} "
                f"times |gravity effort|): {cause.summary}")
    if name == "inertia_error":
        corr = float(np.corrcoef(states.qdd[mask], r)[0, 1]) if r.std() > 0 else 0.0
        return f"residual correlates with acceleration (r = {corr:+.2f}): {cause.summary}"
    return cause.summary
