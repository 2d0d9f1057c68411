"""Helpers shared by the sources and math families: property rules and dynamic ports.

Not a component: the family ``__init__`` does not need to import it.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from deployer.core import InputPort, OutputPort, TaskContext
from deployer.core.types import lookup_type

#: A ``Property(check=...)`` rule: what is wrong with ``value`` for the component, or None.
Check = Callable[[Any, Any], "str | None"]


def shown(value: Any) -> str:
    """A property value as the core's messages show it: ``[1, 2.5]``."""
    items = np.asarray(value).tolist() if not isinstance(value, list) else value
    return "[" + ", ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in items) + "]"


def _entries(k: int) -> str:
    return f"{k} entr{'y' if k == 1 else 'ies'}"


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
        return (f"has {_entries(len(value))} ({shown(value)}), one per element of {of}: "
                f"{sizes} {parts} sum to {total}")
    return rule


class DynamicInterface:
    """Ports and properties whose number depends on properties, made in ``configure_hook``.

    A second configure (from Stopped, without cleanup) keeps a port that is declared again
    with the same type, direction and size, so its connections survive, and keeps a
    property's value; anything no longer declared is removed. ``clear`` (in
    ``cleanup_hook``) removes everything this helper made.
    """

    def __init__(self, comp: TaskContext) -> None:
        self.comp = comp
        self.ports: list[str] = []
        self.props: list[str] = []
        self._keep_ports: list[str] = []
        self._keep_props: list[str] = []

    def begin(self) -> None:
        """Start a (re)declaration; call after the configure checks passed."""
        self._keep_ports, self._keep_props = [], []

    def input(self, name: str, type_name: str, event: bool = False, size: int | None = None,
              doc: str = "") -> InputPort:
        """Declare an input port."""
        old = self.comp.ports.get(name)
        canon = lookup_type(type_name).name
        if (isinstance(old, InputPort) and name in self.ports and old.type == canon
                and old.event == event and old.size == size):
            port = old
        else:
            self.comp.remove_port(name)
            port = self.comp.add_input(name, type_name, event=event, size=size, doc=doc)
        self._keep_ports.append(name)
        return port

    def output(self, name: str, type_name: str, size: int | None = None, doc: str = "") -> OutputPort:
        """Declare an output port."""
        old = self.comp.ports.get(name)
        canon = lookup_type(type_name).name
        if isinstance(old, OutputPort) and name in self.ports and old.type == canon and old.size == size:
            port = old
        else:
            self.comp.remove_port(name)
            port = self.comp.add_output(name, type_name, size=size, doc=doc)
        self._keep_ports.append(name)
        return port

    def property(self, name: str, type_name: str, default: Any = None, doc: str = "",
                 unit: str = "", **rules: Any) -> None:
        """Declare a property (its value is ``comp.<name>``); ``rules`` as for Property."""
        old = self.comp.properties.get(name)
        if old is None or name not in self.props or old.type != type_name:
            self.comp.add_property(name, type_name, default, doc, unit=unit, **rules)
        self._keep_props.append(name)

    def end(self) -> None:
        """Remove what the previous configure made and this one did not declare."""
        for name in self.ports:
            if name not in self._keep_ports:
                self.comp.remove_port(name)
        for name in self.props:
            if name not in self._keep_props:
                self._drop_property(name)
        self.ports, self.props = self._keep_ports, self._keep_props

    def clear(self) -> None:
        """Remove every dynamic port and property (``cleanup_hook``)."""
        for name in self.ports:
            self.comp.remove_port(name)
        for name in self.props:
            self._drop_property(name)
        self.ports, self.props = [], []

    def _drop_property(self, name: str) -> None:
        # the core has no remove_property: the component owns its property table
        self.comp.properties.pop(name, None)
        try:  # not ``vars(comp)``: that would turn the component's inline attributes into a dict
            delattr(self.comp, name)
        except AttributeError:
            pass
