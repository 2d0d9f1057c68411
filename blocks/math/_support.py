"""Helpers shared by the sources and math families: property rules.

Not a component: the family ``__init__`` does not need to import it.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from deployer.core.types import entries, shown

#: A ``Property(check=...)`` rule: what is wrong with ``value`` for the component, or None.
Check = Callable[[Any, Any], "str | None"]


def ordered(lower: str, upper: str) -> tuple[Check, Check]:
    """The rules of a pair of bound properties, ``(rule of lower, rule of upper)``: NaN is
    refused (for bounds that allow +-inf, ``finite=False``) and no element of ``lower`` may
    exceed the same element of ``upper``. Each rule compares with the other's value of the
    moment, so a script moving both bounds past each other writes the widening one first.
    """
    def problem(own: Any, lo: Any, hi: Any, relation: str) -> str | None:
        if np.isnan(own).any():
            return f"holds NaN ({shown(own)}): only numbers, or -inf/inf for no bound"
        if len(lo) != len(hi):
            return None  # the size rules say what is wrong
        bad = np.flatnonzero(np.asarray(lo) > np.asarray(hi)).tolist()  # NaN compares false
        if not bad:
            return None
        return f"{relation} at element(s) {bad}: {lower} {shown(lo)}, {upper} {shown(hi)}"

    def lower_rule(comp: Any, value: Any) -> str | None:
        return problem(value, value, getattr(comp, upper), f"exceeds {upper}")

    def upper_rule(comp: Any, value: Any) -> str | None:
        return problem(value, getattr(comp, lower), value, f"is below {lower}")

    return lower_rule, upper_rule


def one_per_element(sizes: str, of: str = "the inputs") -> Check:
    """The rule of a property with one entry per element of several vectors whose sizes are
    the ints property ``sizes`` (e.g. SmallerLarger's bound per element over all inputs)."""
    def rule(comp: Any, value: Any) -> str | None:
        parts = list(getattr(comp, sizes))
        total = sum(parts)
        if len(value) == total:
            return None
        return (f"has {entries(len(value))} ({shown(value)}), one per element of {of}: "
                f"{sizes} {parts} sum to {total}")
    return rule


