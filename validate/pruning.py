"""Backward pass after the forward selection: drop or simplify findings that later ones made moot.

Greedy forward selection can take a rich cause early because it also soaks up
part of an effect found later (asymmetric friction absorbing the mean of a
gravity error, say). With all other findings kept, each finding is therefore
tried removed, and replaced by every simpler untried cause; the simplest
variant that is not significantly worse wins. The steps are then replayed in
their order so that every reported rms and gain belongs to the final causes.
"""

from __future__ import annotations

from itertools import combinations
from typing import Iterator

import numpy as np

from validate.causes import BY_NAME, CAUSES, NESTED, Cause, added_parameters, unavailable
from validate.derivatives import States
from validate.fitting import Fit, fit, residual
from validate.model import EffortModel
from validate.selection import Selection, Step, Trial, fit_cause, select
from validate.statistics import gain, p_value, rms, significant, test_variance


def _revert(model: EffortModel, nominal: EffortModel, cause: Cause) -> EffortModel:
    coef, nom = model.coefficients(), nominal.coefficients()
    for name in (*cause.frees, *cause.absorbs):
        coef[name] = nom[name]
    return model.with_coefficients(coef)


def _free_of(causes: list[Cause]) -> frozenset[str]:
    free: set[str] = set()
    for cause in causes:
        free = (free | set(cause.frees)) - set(cause.absorbs)
    return frozenset(free)


def _dof(causes: list[Cause]) -> int:
    total, free = 0, frozenset()
    for cause in causes:
        total += added_parameters(cause, free)
        free = (free | set(cause.frees)) - set(cause.absorbs)
    return total


def _refit(states: States, start: EffortModel, causes: list[Cause], mask: np.ndarray) -> Fit:
    return fit(states, start, _free_of(causes), mask)


def _variants(states: States, sel: Selection, causes: list[Cause], i: int):
    """Yield (causes, fit) for finding ``i`` removed or replaced by a simpler cause."""
    others = causes[:i] + causes[i + 1:]
    base = _revert(sel.extended, sel.nominal, causes[i])
    removed = _refit(states, base, others, sel.fit_mask)
    yield others, removed
    names = {c.name for c in causes}
    before = residual(removed.model, states)
    for cand in CAUSES:
        if cand.name in names or _dof([cand]) >= _dof([causes[i]]):
            continue
        if unavailable(cand, states, removed.model, {c.name for c in others}) is not None:
            continue
        result = fit_cause(cand, states, removed.model, _free_of(others), sel.fit_mask, before)
        if result is not None:
            yield others[:i] + [cand] + others[i:], result
    # a rich cause may stand for several simpler ones it contains (per-direction friction for
    # a Coulomb and a viscous change): try those together
    parts = [BY_NAME[n] for n in NESTED.get(causes[i].name, ()) if n not in names]
    for size in range(2, len(parts) + 1):
        for combo in combinations(parts, size):
            if _dof(list(combo)) >= _dof([causes[i]]):
                continue
            taken = {c.name for c in others}
            if any(unavailable(c, states, removed.model, taken) is not None for c in combo):
                continue
            variant = others[:i] + list(combo) + others[i:]
            yield variant, _refit(states, removed.model, variant, sel.fit_mask)


def _replay(states: States, sel: Selection, causes: list[Cause], final: EffortModel,
            old_steps: dict[str, Step], replaced: dict[str, str]) -> list[Step]:
    steps: list[Step] = []
    model, done = sel.nominal, []
    for cause in causes:
        before = residual(model, states)
        rss0 = float(before[sel.fit_mask] @ before[sel.fit_mask])
        hold0 = rms(before[sel.hold_mask])
        noise = test_variance(before, states, sel.fit_mask)
        done.append(cause)
        start = final
        for later in causes[len(done):]:
            start = _revert(start, sel.nominal, later)
        result = _refit(states, start, done, sel.fit_mask)
        hold1 = rms(residual(result.model, states)[sel.hold_mask])
        dof = added_parameters(cause, _free_of(done[:-1]))
        trial = Trial(cause, result.model, _free_of(done), dof, result.rss, hold1,
                      p_value(rss0, result.rss, dof, noise), gain(rss0, result.rss),
                      (1.0 - hold1 / hold0) if hold0 > 0 else 0.0)
        old = old_steps.get(replaced.get(cause.name, cause.name))
        steps.append(Step(trial, rss0, before, old.alternatives if old else {},
                          old.rejected_simpler if old else {}, replaced.get(cause.name)))
        model = result.model
    return steps


def simplify(states: States, sel: Selection) -> Selection:
    """Remove or simplify findings that are not needed next to the others."""
    causes = [step.trial.cause for step in sel.steps]
    if not causes:
        return sel
    replaced: dict[str, str] = {}
    extended, modified, changed = sel.extended, False, True
    while changed:
        changed = False
        final = residual(extended, states)
        rss_full = float(final[sel.fit_mask] @ final[sel.fit_mask])
        noise = test_variance(final, states, sel.fit_mask)
        current = Selection(sel.nominal, extended, sel.steps, sel.fit_mask, sel.hold_mask)
        for i, cause in enumerate(causes):
            if any(set(cause.absorbs) & set(c.frees) for c in causes[:i]):
                continue  # it took over an earlier finding's terms; removing it is not local
            best: tuple[list[Cause], Fit] | None = None
            for variant, result in _variants(states, current, causes, i):
                if significant(result.rss, rss_full, _dof(causes) - _dof(variant), noise):
                    continue
                if best is None or (_dof(variant), result.rss) < (_dof(best[0]), best[1].rss):
                    best = (variant, result)
            if best is not None:
                for name in {c.name for c in best[0]} - {c.name for c in causes}:
                    replaced[name] = replaced.pop(cause.name, cause.name)
                causes, extended = best[0], best[1].model
                modified = changed = True
                break
    if not modified:
        return sel
    old_steps = {step.trial.cause.name: step for step in sel.steps}
    dropped = False
    while True:
        steps = _replay(states, sel, causes, extended, old_steps, replaced)
        # a part that stood in for a richer finding must pass the forward test in its own
        # place too, or it is noise the richer one carried along
        weak = [s for s in steps if s.replaces is not None and not s.trial.counts]
        if not weak:
            break
        drop = min(weak, key=lambda s: s.trial.gain).trial.cause
        causes = [c for c in causes if c is not drop]
        extended = _refit(states, _revert(extended, sel.nominal, drop), causes, sel.fit_mask).model
        replaced.pop(drop.name, None)
        dropped = True
    out = Selection(sel.nominal, steps[-1].trial.model if steps else sel.nominal, steps,
                    sel.fit_mask, sel.hold_mask, sel.not_tried)
    # without the noise, what the parts explain together is no longer explained: look again
    # (the richer finding, or the cause it had stood for, may now be the forward choice)
    return select(states, sel.nominal, sel.fit_mask, sel.hold_mask, start=out) if dropped else out



class StandIns:
    """Every other cause fitted in the place of each finding of one selection, next to the
    other findings (refitted without it); made once per finding, since the swaps here and
    separability.swaps ask for the same fits of the same selection."""

    def __init__(self, states: States, sel: Selection) -> None:
        self.states, self.sel = states, sel
        self.causes = [step.trial.cause for step in sel.steps]
        self._fits: dict[int, list[tuple[Cause, Fit]]] = {}

    def of(self, i: int) -> list[tuple[Cause, Fit]]:
        """(cause, fit) pairs for finding ``i``, in CAUSES order (findings themselves left out)."""
        if i not in self._fits:
            self._fits[i] = list(self._fit(i))
        return self._fits[i]

    def _fit(self, i: int) -> Iterator[tuple[Cause, Fit]]:
        states, sel, causes = self.states, self.sel, self.causes
        others = causes[:i] + causes[i + 1:]
        names = {c.name for c in causes}
        base = _refit(states, _revert(sel.extended, sel.nominal, causes[i]), others, sel.fit_mask)
        before = residual(base.model, states)
        for cand in CAUSES:
            if cand.name in names:
                continue
            if unavailable(cand, states, base.model, {c.name for c in others}) is not None:
                continue
            alt = fit_cause(cand, states, base.model, _free_of(others), sel.fit_mask, before)
            if alt is not None:
                yield cand, alt


def swap_better(states: States, sel: Selection, stand: StandIns | None = None) -> Selection | None:
    """The findings with one of them swapped for another cause that explains the data
    significantly better (a richer or an equally rich one: a centre-of-mass angle that an
    offset had stood for over a small range of positions), or None if no swap does.
    ``stand``: the selection's StandIns, if the caller keeps them for later."""
    causes = [step.trial.cause for step in sel.steps]
    if not causes:
        return None
    stand = stand if stand is not None else StandIns(states, sel)
    final = residual(sel.extended, states)
    rss_full = float(final[sel.fit_mask] @ final[sel.fit_mask])
    noise = test_variance(final, states, sel.fit_mask)
    best: tuple[list[Cause], Fit] | None = None
    for i, cause in enumerate(causes):
        if any(set(cause.absorbs) & set(c.frees) for c in causes[:i]):
            continue
        others = causes[:i] + causes[i + 1:]
        for cand, alt in stand.of(i):
            extra = _dof(others + [cand]) - _dof(causes)
            if significant(rss_full, alt.rss, max(extra, 1), noise) and (
                    best is None or alt.rss < best[1].rss):
                best = (others[:i] + [cand] + others[i:], alt)
    if best is None:
        return None
    variant, result = best
    old_steps = {step.trial.cause.name: step for step in sel.steps}
    steps = _replay(states, sel, variant, result.model, old_steps, {})
    return Selection(sel.nominal, steps[-1].trial.model, steps, sel.fit_mask, sel.hold_mask,
                     sel.not_tried)
