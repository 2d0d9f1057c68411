"""Greedy forward selection of causes, with parsimony between nested ones and a held-out check.

At each step every available cause is fitted together with the causes found
so far (all their coefficients refitted). A candidate counts only if it lowers
the residual significantly (chi-square test against the white-noise level,
at least MIN_GAIN in rms) and also on the held-out blocks. Of the counting
candidates the best is taken, except that a simpler one (fewer added
parameters) wins whenever the best is not significantly better than it: so
offset beats asymmetric friction on a constant residual, Coulomb beats it on
symmetric friction.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from validate.causes import BY_NAME, CAUSES, Cause, added_parameters, prepare, unavailable
from validate.derivatives import States
from validate.fitting import Fit, fit, novelty, residual
from validate.model import LINEAR, EffortModel
from validate.ripple import period_brackets
from validate.statistics import (ALPHA, MIN_GAIN, gain, p_value, residual_noise, rms,
                                 significant, test_variance)

BLOCKS = 8                # blocks per segment for the fit / held-out split
HELD_OUT = (2, 5)         # which blocks are held out (a quarter, spread over the run)
MIN_NOVELTY = 0.05        # a candidate column must be this far from collinear with free ones


@dataclass(frozen=True)
class Trial:
    """One candidate fitted at one step."""

    cause: Cause
    model: EffortModel
    free: frozenset[str]
    dof: int
    rss: float
    hold_rms: float
    p: float
    gain: float
    hold_gain: float

    @property
    def counts(self) -> bool:
        """Significant in the fit data and better on the held-out data."""
        return self.p < ALPHA and self.gain >= MIN_GAIN and self.hold_gain >= MIN_GAIN / 2


@dataclass(frozen=True)
class Step:
    """An accepted cause with the residual before it and the alternatives it beat."""

    trial: Trial
    rss_before: float
    residual_before: np.ndarray
    alternatives: dict[str, float]
    rejected_simpler: dict[str, float]
    replaces: str | None = None


@dataclass
class Selection:
    """Result of the forward selection on one data set."""

    nominal: EffortModel
    extended: EffortModel
    steps: list[Step]
    fit_mask: np.ndarray
    hold_mask: np.ndarray
    not_tried: dict[str, str] = field(default_factory=dict)


def split_masks(states: States) -> tuple[np.ndarray, np.ndarray]:
    """Split the valid samples of every segment into fit blocks and held-out blocks."""
    fit_mask = np.zeros(states.n, dtype=bool)
    hold_mask = np.zeros(states.n, dtype=bool)
    for seg in states.segments:
        idx = np.nonzero(states.usable[seg])[0] + seg.start
        for i, block in enumerate(np.array_split(idx, BLOCKS)):
            (hold_mask if i in HELD_OUT else fit_mask)[block] = True
    return fit_mask, hold_mask


def fit_cause(cause: Cause, states: States, model: EffortModel, free: frozenset[str],
               fit_mask: np.ndarray, before: np.ndarray) -> Fit | None:
    """Fit ``cause`` on top of ``model`` with the already ``free`` coefficients refitted."""
    start = prepare(cause, model)
    new_free = (free | set(cause.frees)) - set(cause.absorbs)
    if cause.name == "position_ripple":
        best = None
        for lo, hi in period_brackets(states.q[fit_mask], before[fit_mask]):
            trial = fit(states, start.with_coefficients({"ripple_period": (lo * hi) ** 0.5}),
                        new_free, fit_mask, period_bracket=(lo, hi))
            if best is None or trial.rss < best.rss:
                best = trial
        return best
    return fit(states, start, new_free, fit_mask, wide=frozenset(cause.frees))


def _trials(states: States, model: EffortModel, free: frozenset[str], found: set[str],
            fit_mask: np.ndarray, hold_mask: np.ndarray, not_tried: dict[str, str]) -> list[Trial]:
    before = residual(model, states)
    rss0 = float(before[fit_mask] @ before[fit_mask])
    hold0 = rms(before[hold_mask])
    noise = test_variance(before, states, fit_mask)
    trials = []
    for cause in CAUSES:
        reason = unavailable(cause, states, model, found)
        if reason is None and all(name in LINEAR for name in cause.frees):
            old = free - set(cause.absorbs)
            share = novelty(states, prepare(cause, model), old, cause.frees, fit_mask)
            if share < MIN_NOVELTY:
                reason = "cannot be told apart from the terms already fitted"
        if reason is not None:
            not_tried[cause.name] = reason
            continue
        result = fit_cause(cause, states, model, free, fit_mask, before)
        if result is None:
            not_tried[cause.name] = "no periodic structure over position"
            continue
        not_tried.pop(cause.name, None)
        dof = added_parameters(cause, free)
        hold1 = rms(residual(result.model, states)[hold_mask])
        trials.append(Trial(
            cause=cause, model=result.model,
            free=(free | set(cause.frees)) - set(cause.absorbs), dof=dof, rss=result.rss,
            hold_rms=hold1, p=p_value(rss0, result.rss, dof, noise), gain=gain(rss0, result.rss),
            hold_gain=(1.0 - hold1 / hold0) if hold0 > 0 else 0.0,
        ))
    return trials


def _choose(trials: list[Trial], noise: float) -> tuple[Trial | None, dict[str, float]]:
    counting = [t for t in trials if t.counts]
    if not counting:
        return None, {}
    best = min(counting, key=lambda t: t.rss)
    rejected: dict[str, float] = {}
    while True:
        simpler = [t for t in counting if t.dof < best.dof
                   and not significant(t.rss, best.rss, best.dof - t.dof, noise)]
        if not simpler:
            break
        best = min(simpler, key=lambda t: t.rss)
    for t in counting:
        if t.dof < best.dof:
            rejected[t.cause.name] = gain(t.rss, best.rss)
    return best, rejected


def select(states: States, nominal: EffortModel, fit_mask: np.ndarray,
           hold_mask: np.ndarray, start: Selection | None = None) -> Selection:
    """Add causes one after another until no candidate improves the model significantly
    (from the nominal model, or from the findings of ``start``)."""
    model, free, found = nominal, frozenset(), set()
    steps: list[Step] = []
    not_tried: dict[str, str] = {}
    if start is not None:
        steps = list(start.steps)
        model = start.extended
        for step in steps:
            free = (free | set(step.trial.cause.frees)) - set(step.trial.cause.absorbs)
            found.add(step.trial.cause.name)
        not_tried = dict(start.not_tried)
    for _ in range(len(CAUSES) - len(steps)):
        before = residual(model, states)
        rss0 = float(before[fit_mask] @ before[fit_mask])
        noise = test_variance(before, states, fit_mask)
        trials = _trials(states, model, free, found, fit_mask, hold_mask, not_tried)
        best, rejected = _choose(trials, noise)
        if best is None:
            break
        alternatives = {t.cause.name: t.gain for t in sorted(trials, key=lambda t: t.rss)}
        steps.append(Step(best, rss0, before, alternatives, rejected))
        model, free = best.model, best.free
        found.add(best.cause.name)
    return Selection(nominal, model, steps, fit_mask, hold_mask, not_tried)


#: The order in which full_model_noise frees the causes: per-direction friction first (it
#: takes Coulomb and viscous friction in), the ripple late (its periods come from what the
#: others leave), then the delay (searched once, not again inside the ripple's search) and
#: load friction (bilinear in the gravity: every trial value of the delay would iterate).
_RICHEST_ORDER = ("asymmetric_friction", "offset", "gravity_error", "inertia_error",
                  "position_ripple", "time_delay", "load_proportional_friction")


def full_model_noise(states: States, nominal: EffortModel, fit_mask: np.ndarray
                     ) -> tuple[float, np.ndarray]:
    """The test noise level from the residual of the richest model (richest_model), and that
    residual. If the truth lies in the causes' span, what it leaves is noise; if not, the
    level is high and the tests cautious."""
    rest = residual(richest_model(states, nominal, fit_mask), states)
    return residual_noise(rest, states, fit_mask) * states.inflation, rest


def richest_model(states: States, nominal: EffortModel, fit_mask: np.ndarray) -> EffortModel:
    """The nominal model with every available cause free at once."""
    model, free, found = nominal, frozenset(), set()
    for name in _RICHEST_ORDER:
        cause = BY_NAME[name]
        if unavailable(cause, states, model, found) is not None:
            continue
        if all(n in LINEAR for n in cause.frees):
            old = free - set(cause.absorbs)
            if novelty(states, prepare(cause, model), old, cause.frees, fit_mask) < MIN_NOVELTY:
                continue
        result = fit_cause(cause, states, model, free, fit_mask, residual(model, states))
        if result is None:
            continue
        model, found = result.model, found | {name}
        free = (free | set(cause.frees)) - set(cause.absorbs)
    return model
