"""Properties: typed configuration values of a component, declared once on the class."""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import PropertyTypeError
from .types import PROPERTY_TYPES, coerce, entries, is_sequence, lookup_type, shown


@dataclass
class Property:
    """Declare a property on a component class.

    ``Property("array", [1.0], "gain per element", unit="-")`` as a class attribute makes
    ``self.<attr>`` a plain instance attribute holding the coerced value, and exposes it to
    scripts under ``name`` (default: the attribute name) and any ``aliases``.

    The declaration also says what a valid value is, checked by the core before every
    start and on every write while the component runs (a refused write keeps the old
    value and fails the statement that made it):

    - ``size``: the name of the component attribute (usually another property) whose
      value the number of entries must equal;
    - ``finite``: every number finite (default for double and array properties);
    - ``min``/``max``: bounds on every number (inclusive), ``positive``: every number > 0;
    - ``check(component, value)``: any other rule, returning what is wrong or None;
    - ``structural``: the value shapes the component's ports or state at configure, so
      it cannot change while the component runs (stop, set, configure again).
    """
    type: str
    default: Any = None
    doc: str = ""
    unit: str = ""
    name: str = ""
    aliases: tuple[str, ...] = ()
    attr: str = ""
    size: str | None = None
    finite: bool | None = None
    min: float | None = None
    max: float | None = None
    positive: bool = False
    check: Callable[[Any, Any], str | None] | None = None
    structural: bool = False

    def __post_init__(self) -> None:
        if self.type not in PROPERTY_TYPES:
            raise ValueError(f"unknown property type {self.type!r}; one of {PROPERTY_TYPES}")
        if self.finite is None:
            self.finite = self.type in ("double", "array")

    def __set_name__(self, owner: type, attr: str) -> None:
        self.attr = attr
        if not self.name:
            self.name = attr

    def initial(self) -> Any:
        """The default, coerced (a fresh copy for mutable types)."""
        if self.default is None:
            return lookup_type(self.type).default()
        return coerce(self.type, self.default, f"default of property '{self.name}'")

    def problem(self, owner: Any, value: Any) -> str | None:
        """What is wrong with ``value`` (coerced) for this property of ``owner``, or None."""
        if self.size is not None:
            n = getattr(owner, self.size, None)
            if isinstance(n, (int, np.integer)) and not isinstance(n, bool) and len(value) != n:
                return f"has {entries(len(value))} ({shown(value)}), {self.size} is {n}"
        numbers = _numbers(self.type, value)
        for i, v in numbers:
            where = f"[{i}]" if i is not None else ""
            if self.finite and not math.isfinite(v):
                return f"{where} = {v:g} is not a finite number"
            if self.positive and not v > 0:
                return f"{where} = {v:g} must be positive"
            if self.min is not None and not v >= self.min:
                return f"{where} = {v:g} must be at least {self.min:g}"
            if self.max is not None and not v <= self.max:
                return f"{where} = {v:g} must be at most {self.max:g}"
        if self.check is not None:
            return self.check(owner, value)
        return None


def _numbers(type_name: str, value: Any) -> list[tuple[int | None, float]]:
    if type_name in ("double", "int", "uint"):
        return [(None, float(value))]
    if type_name in ("array", "ints"):
        return [(i, float(v)) for i, v in enumerate(np.asarray(value).tolist())]
    return []


def joined(what: str, problem: str) -> str:
    """``what`` and a ``Property.problem``: ``property G.gain[1] = nan is not ...``."""
    return what + ("" if problem.startswith(("[", " ")) else " ") + problem


class PropertySlot:
    """A property of one component instance: reads and writes go through the owner."""
    __slots__ = ("owner", "decl", "name")

    def __init__(self, owner: Any, decl: Property, name: str) -> None:
        self.owner = owner
        self.decl = decl
        self.name = name

    @property
    def type(self) -> str:
        """The property's script type."""
        return self.decl.type

    def get(self) -> Any:
        """The current value."""
        return getattr(self.owner, self.decl.attr)

    def set(self, value: Any) -> None:
        """Coerce and store ``value``; raise PropertyTypeError with the expected type, or,
        on a running component, when the value breaks the declaration (the old value stays)."""
        what = f"property {self.owner.name}.{self.name}"
        pinned = getattr(self.owner, "pinned", None)
        if pinned and self.name in pinned:
            value = pinned[self.name]  # a command-line --set wins over the scripts
        value = coerce(self.decl.type, value, what)
        if getattr(self.owner, "is_running", False):
            self._check_running(value, what)
        elif self.decl.structural and getattr(self.owner, "is_configured", False) and not same_value(value, self.get()):
            # the component was configured with the old value: it must configure again
            self.owner.configured_with_stale.add(self.name)
        setattr(self.owner, self.decl.attr, value)

    def _check_running(self, value: Any, what: str) -> None:
        if self.decl.structural:
            if same_value(value, self.get()):
                return
            raise PropertyTypeError(f"{what} cannot change while {self.owner.name} runs: it shapes "
                                    "the component at configure (stop it, set it, configure again)")
        problem = self.decl.problem(self.owner, value)
        if problem:
            old = self.get()
            raise PropertyTypeError(f"{joined(what, problem)}: refused while {self.owner.name} runs; "
                                    f"it stays {shown(old) if is_sequence(old) else repr(old)}")

    def check(self) -> str | None:
        """What is wrong with the current value (``property X.p ...``), or None."""
        problem = self.decl.problem(self.owner, self.get())
        return joined(f"property {self.name}", problem) if problem else None

    def pin(self, value: Any) -> None:
        """Set ``value`` and keep it: later writes (from scripts) are replaced by it. A value
        the property refuses is not pinned (the old value and pin stay)."""
        pinned = self.owner.pinned
        new = coerce(self.decl.type, value, f"property {self.owner.name}.{self.name}")
        old = pinned.get(self.name, _UNSET)
        pinned[self.name] = new
        try:
            self.set(new)
        except Exception:
            if old is _UNSET:
                del pinned[self.name]
            else:
                pinned[self.name] = old
            raise


_UNSET = object()


def same_value(a: Any, b: Any) -> bool:
    """Equal values, element by element at any depth (a list equals the array of its
    elements); values that cannot be compared are not the same."""
    if is_sequence(a) or is_sequence(b):
        return is_sequence(a) and is_sequence(b) and len(a) == len(b) and \
            all(same_value(x, y) for x, y in zip(list(a), list(b)))
    try:
        return bool(a == b)
    except Exception:  # noqa: BLE001 - an odd type's comparison: treat as different
        return False
