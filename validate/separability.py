"""What this data cannot tell apart, said instead of guessed.

For every finding F of the final set S, every other cause C is fitted in F's place
(S without F, plus C). If that explains the data as well as S (S is not
significantly better, by the selection's own test), F is *not separable* from C on
this data: an offset from per-direction Coulomb friction (the same function while
moving), inertia from a delay when the motion is slow (a delay times viscous
friction is an acceleration term), a centre-of-mass angle from an offset over a
small range of positions, load-proportional from Coulomb friction when the load
hardly changes. Being explained by a cause that merely generalises F (Coulomb or
viscous friction by per-direction friction) is not a confound: the data then says
the friction is symmetric.

A swap misses a confound when the final set holds both a cause and what stands in for
the other: a centre-of-mass angle that took the offset a per-direction friction makes
while moving, with Coulomb and viscous friction found beside it. So every other cause C
is also fitted *beside* S: when F's coefficients are then known INFLATION times less
precisely (their standard errors, on the same noise) and no longer to SIZE_TOLERANCE of
F's change from the nominal model (two standard errors), the data cannot size F once C
may be present: F is *confounded* with C.

Two questions need more than a swap:

- mass or gravity amplitude: a mass error changes the inertia with the gravity
  (a load m at radius l: gravity m g l, inertia m l^2), a lever or radius error
  only the gravity. The inertia is fitted next to the gravity error; if a change
  of the size a mass error would bring (at most the nominal inertia times the
  relative gravity change) is within two standard errors of what the data allows,
  the two are not separable; otherwise the data says which.
- the offset's split: while moving, an offset o and Coulomb levels c+, c- are seen
  only as c+ + o and c- - o. At standstill the friction is anywhere within the
  breakaway band; the middle of the efforts held at standstill, approached from
  both directions, is an estimate of the offset. It is reported with its spread,
  together with what else the data holds (both directions, gravity).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from validate.basis import predict
from validate.causes import CAUSES, NESTED, unavailable
from validate.derivatives import States
from validate.fitting import fit, residual
from validate.model import LINEAR, EffortModel
from validate.pruning import StandIns, _dof, _free_of
from validate.selection import Selection
from validate.statistics import significant, test_variance
from validate.uncertainty import covariance

#: Causes that contain a finding as a special case: being explained by them is no confound.
GENERALISES: dict[str, frozenset[str]] = {
    "coulomb_friction": frozenset({"asymmetric_friction"}),
    "viscous_friction": frozenset({"asymmetric_friction"}),
}
MIN_STANDSTILL = 0.2      # [s] a standstill shorter than this holds no settled effort
INFLATION = 3.0           # a finding's standard errors this many times larger with C beside it
SIZE_TOLERANCE = 0.2      # ... and two of them more than this share of the finding's change


def _not_worse(rss_alt: float, rss_full: float, dof: int, noise: float) -> bool:
    return not significant(rss_alt, rss_full, max(dof, 1), noise)


def swaps(states: States, sel: Selection, stand: StandIns | None = None
          ) -> dict[str, dict[str, float]]:
    """For each finding, the causes that explain the data as well in its place:
    {finding: {cause: rms with that cause instead}}. ``stand``: the selection's StandIns
    if swap_better already fitted them."""
    stand = stand if stand is not None and stand.sel is sel else StandIns(states, sel)
    causes = [step.trial.cause for step in sel.steps]
    final = residual(sel.extended, states)
    rss_full = float(final[sel.fit_mask] @ final[sel.fit_mask])
    noise = test_variance(final, states, sel.fit_mask)
    n = max(int(sel.fit_mask.sum()), 1)
    out: dict[str, dict[str, float]] = {}
    for i, cause in enumerate(causes):
        others = causes[:i] + causes[i + 1:]
        found: dict[str, float] = {}
        for cand, alt in stand.of(i):
            if cand.name in GENERALISES.get(cause.name, ()):
                continue
            dof = _dof(causes) - _dof(others + [cand])
            if _not_worse(alt.rss, rss_full, dof, noise):
                found[cand.name] = math.sqrt(alt.rss / n)
        out[cause.name] = found
    return out


def confounds(states: States, sel: Selection) -> dict[str, dict[str, float]]:
    """For each finding, the causes that, fitted beside the final set, leave it unsized
    (see the module's docstring): {finding: {cause: how many times its standard errors
    grow}}. Only causes linear in their coefficients are tried (a delay or a ripple
    period is a search; their confounds show in the swaps)."""
    causes = [step.trial.cause for step in sel.steps]
    names = {c.name for c in causes}
    mask = sel.fit_mask
    noise = test_variance(residual(sel.extended, states), states, mask)
    base = covariance(states, sel.extended, _free_of(causes), mask, noise)
    coef, start = sel.extended.coefficients(), sel.nominal.coefficients()
    out: dict[str, dict[str, float]] = {c.name: {} for c in causes}
    for cand in CAUSES:
        if unavailable(cand, states, sel.extended, names) or not set(cand.frees) <= set(LINEAR):
            continue
        free = _free_of(causes + [cand])
        trial = fit(states, sel.extended, free, mask)
        wide = covariance(states, trial.model, free, mask, noise)
        for cause in causes:
            if cand.name in GENERALISES.get(cause.name, ()) or cause.name in NESTED.get(cand.name, ()) \
                    or cand.name in NESTED.get(cause.name, ()):
                continue        # one contains the other: no confound (see swaps, offset_split)
            kept = [n for n in cause.frees if n in free and base.std(n) > 0.0]
            if not kept:
                continue
            grows = max(wide.std(n) / base.std(n) for n in kept)
            change = math.sqrt(sum((coef[n] - start[n]) ** 2 for n in kept))
            spread = 2.0 * math.sqrt(sum(wide.std(n) ** 2 for n in kept))
            if grows >= INFLATION and spread > SIZE_TOLERANCE * change:
                out[cause.name][cand.name] = grows
    return out


def mass_or_amplitude(states: States, sel: Selection) -> dict[str, Any] | None:
    """Can the data tell a mass error (gravity and inertia) from a gravity-amplitude error?"""
    causes = [step.trial.cause for step in sel.steps]
    names = {c.name for c in causes}
    if "gravity_error" not in names or "inertia_error" in names:
        return None
    nominal, extended = sel.nominal, sel.extended
    if nominal.gravity_amplitude <= 0.0 or nominal.inertia <= 0.0:
        return None
    relative = (extended.gravity_amplitude - nominal.gravity_amplitude) / nominal.gravity_amplitude
    free = _free_of(causes) | {"inertia"}
    trial = fit(states, extended, free, sel.fit_mask)
    noise = test_variance(residual(trial.model, states), states, sel.fit_mask)
    error = covariance(states, trial.model, free, sel.fit_mask, noise).std("inertia")
    change = trial.model.inertia - nominal.inertia
    implied = abs(relative) * nominal.inertia
    separable = 2.0 * error < 0.5 * implied
    if not separable:
        verdict = (f"not separable from this data: a mass error would change the inertia by up to "
                   f"{implied:.3g} ({100 * abs(relative):.1f} %), and the inertia is known only to "
                   f"+-{2 * error:.3g} (2 standard errors)")
    elif abs(change) < 2.0 * error:
        verdict = (f"a gravity-amplitude (lever or centre-of-mass radius) error: the inertia is unchanged "
                   f"within +-{2 * error:.3g}, while a mass error carrying all the inertia would change "
                   f"it by {implied:.3g}; a mass error is possible only with a share of the inertia "
                   f"below {min(1.0, 2 * error / implied) * 100:.0f} %")
    else:
        verdict = (f"a mass error: the inertia changes too, by {change:+.3g} +- {error:.3g} "
                   f"({100 * change / implied * np.sign(relative):.0f} % of what a mass carrying all "
                   f"the inertia would give)")
    return {"separable": bool(separable), "inertia_change": change, "inertia_error": error,
            "implied_by_mass": implied, "verdict": verdict}


def offset_split(states: States, sel: Selection) -> dict[str, Any]:
    """What the data says about an offset against per-direction Coulomb friction."""
    v = states.direction_velocity
    moving = states.valid & states.moving
    pos, neg = int(np.sum(moving & (v > 0))), int(np.sum(moving & (v < 0)))
    static = _without_motion_terms(sel.extended)
    held = states.u - predict(static, states)
    runs: list[tuple[float, float]] = []       # (approach direction, mean held effort)
    for seg, cond in zip(states.segments, states.conditioning or (None,) * len(states.segments)):
        still = ~states.moving[seg] & states.valid[seg]
        t = states.t[seg]
        edge = cond.transient() if cond is not None else 0.0
        k = 0
        while k < still.size:
            if not still[k]:
                k += 1
                continue
            j = k
            while j < still.size and still[j]:
                j += 1
            inner = (t[k:j] > t[k] + edge) & (t[k:j] < t[j - 1] - edge)
            if t[j - 1] - t[k] >= MIN_STANDSTILL + 2 * edge and inner.any() and k > 0:
                before = v[seg][max(0, k - 20):k]
                direction = float(np.sign(before[np.argmax(np.abs(before))])) if before.size else 0.0
                runs.append((direction, float(np.mean(held[seg][k:j][inner]))))
            k = j
    gravity_varies = _gravity_spread(states, sel.extended)
    out: dict[str, Any] = {"moving_samples": {"positive": pos, "negative": neg},
                           "standstill_intervals": len(runs),
                           "gravity_spread": gravity_varies}
    from_pos = [m for d, m in runs if d > 0]
    from_neg = [m for d, m in runs if d < 0]
    if from_pos and from_neg:
        middle = 0.5 * (float(np.mean(from_pos)) + float(np.mean(from_neg)))
        spread = 0.5 * (float(np.std(from_pos)) / math.sqrt(len(from_pos))
                        + float(np.std(from_neg)) / math.sqrt(len(from_neg)))
        out.update(standstill_offset=middle, standstill_offset_error=spread,
                   held_after_positive=float(np.mean(from_pos)),
                   held_after_negative=float(np.mean(from_neg)))
        out["verdict"] = (
            f"standstill: {len(runs)} holds, the effort beyond gravity {np.mean(from_pos):+.4g} after "
            f"moving positive and {np.mean(from_neg):+.4g} after moving negative; their middle, "
            f"{middle:+.4g} +- {spread:.2g}, is the offset the data supports if the breakaway band is "
            f"symmetric (the rest of the per-direction difference is friction)")
    else:
        out["verdict"] = ("no standstill held after moving in both directions: while moving, an offset "
                          "and a difference of the Coulomb levels are the same function, so the data "
                          "cannot split them")
    return out


def _without_motion_terms(model: EffortModel) -> EffortModel:
    coef = model.coefficients()
    for name in ("inertia", "viscous", "coulomb", "offset", "coulomb_pos", "coulomb_neg",
                 "viscous_pos", "viscous_neg", "load_friction"):
        coef[name] = 0.0
    return model.with_coefficients(coef)


def _gravity_spread(states: States, model: EffortModel) -> float:
    """How much the gravity effort varies over the fitted samples, relative to its size."""
    if model.gravity_amplitude == 0.0 or states.q is None:
        return 0.0
    only = EffortModel(gravity_amplitude=model.gravity_amplitude, gravity_phase=model.gravity_phase)
    g = predict(only, states)[states.usable]
    return float(np.std(g) / model.gravity_amplitude) if g.size else 0.0
