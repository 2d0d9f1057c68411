"""Name resolution: what ``a.b.c`` means against the deployer, its services and its peers.

Lookups raise LookupFailed (with close-match suggestions); the interpreter turns that into
a ScriptError at the name's position.
"""
from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from deployer.core.component import TaskContext
from deployer.core.errors import DeployerError, LookupFailed, suggest
from deployer.core.lifecycle import State
from deployer.core.operations import Operation
from deployer.core.ports import InputPort, OutputPort, Port
from deployer.core.properties import PropertySlot
from deployer.core.types import describe
from deployer.core.service import Service

from .values import CONSTANTS

#: How to get a commonly used service that is not loaded yet.
SERVICE_HINTS = {"print": 'require("print")', "os": 'loadService("<deployer name>", "os")',
                 "ros": 'import("rtt_ros")'}


class Bound:
    """An operation together with the service or component it belongs to."""

    def __init__(self, op: Operation, owner: Service, path: str) -> None:
        self.op = op
        self.owner = owner
        self.path = path

    def __call__(self, *args: Any) -> Any:
        return self.op(*args)

    @property
    def component(self) -> Any:
        """The object whose ``last_error`` explains a failure."""
        return getattr(self.owner, "component", self.owner)


class Method:
    """A builtin function or a method of a port or value, with an arity check."""

    def __init__(self, path: str, fn: Callable[..., Any], min_args: int = 0,
                 max_args: int | None = 0, owner: Any = None, usage: str = "") -> None:
        self.path = path
        self.fn = fn
        self.min_args = min_args
        self.max_args = max_args
        self.owner = owner
        self.usage = usage or f"{path}()"

    def __call__(self, *args: Any) -> Any:
        n = len(args)
        if n < self.min_args or (self.max_args is not None and n > self.max_args):
            expected = (str(self.min_args) if self.max_args == self.min_args else
                        f"at least {self.min_args}" if self.max_args is None else
                        f"{self.min_args} to {self.max_args}")
            raise DeployerError(f"{self.path} takes {expected} arguments, got {n}: {self.usage}")
        return self.fn(*args)

    @property
    def component(self) -> Any:
        """The object whose ``last_error`` explains a failure (a port's component)."""
        return getattr(self.owner, "owner", self.owner)


CALLABLES = (Bound, Method)


def _members(obj: Service) -> dict[str, str]:
    """Every member name of a service or component and its kind."""
    kinds: dict[str, str] = {}
    for kind, names in (("peer", getattr(obj, "peers", {})), ("property", obj.properties),
                        ("property", getattr(obj, "property_aliases", {})),
                        ("operation", obj.operations), ("port", obj.ports),
                        ("service", obj.services)):
        for n in names:
            kinds[n] = kind
    return kinds


ANY_MEMBER = "port, property, operation, service or peer"


def not_found(name: str, where: str, kinds: dict[str, str], what: str = ANY_MEMBER) -> LookupFailed:
    """A lookup error naming the kind of the closest candidate ("has no port 'encodr1'")."""
    matches = difflib.get_close_matches(name, list(kinds), n=3, cutoff=0.6)
    kind = kinds[matches[0]] if matches else what
    return LookupFailed(f"{where} has no {kind} '{name}'{suggest(name, kinds)}")


def service_member(obj: Service, name: str) -> Any:
    """``obj.name`` on a component or service: sub-service, port, property, operation or peer."""
    if name in obj.services:
        return obj.services[name]
    if name in obj.ports:
        return obj.ports[name]
    if name in obj.properties or name in getattr(obj, "property_aliases", {}):
        return obj.property(name)
    if name in obj.operations:
        return Bound(obj.operations[name], obj, f"{obj.full_name}.{name}")
    peers = getattr(obj, "peers", None)
    if peers and name in peers:
        return peers[name]
    err = not_found(name, obj.full_name, _members(obj))
    if "did you mean" not in str(err) and isinstance(obj, TaskContext) and obj.state == State.PreOperational:
        err = LookupFailed(f"{err} (some ports and properties only exist after {obj.name}.configure())")
    return _raise(err)


def _raise(err: Exception) -> Any:
    raise err


def property_of(obj: Service, name: str) -> Any:
    """``obj.name`` as an assignment target: suggestions come from the properties only."""
    if name in _members(obj):
        return service_member(obj, name)
    names = [*obj.properties, *getattr(obj, "property_aliases", {})]
    raise not_found(name, obj.full_name, {n: "property" for n in names}, "property")


def port_member(port: Port, name: str) -> Method:
    """The script methods of a port: connected, disconnect, and read/clear or write/last."""
    path = f"{port.full_name}.{name}"
    methods: dict[str, Method] = {
        "connected": Method(path, port.connected, owner=port),
        "disconnect": Method(path, lambda: port.disconnect() or True, owner=port),
    }
    if isinstance(port, InputPort):
        methods["read"] = Method(path, lambda: port.read()[1], owner=port)
        methods["clear"] = Method(path, lambda: port.clear() or True, owner=port)
    if isinstance(port, OutputPort):
        methods["write"] = Method(path, lambda v: port.write(v) or True, 1, 1, port, f"{path}(value)")
        # ours: the last sample written, so a script can print a result after the run
        methods["last"] = Method(path, lambda: port.last, owner=port)
    if name in methods:
        return methods[name]
    raise not_found(name, f"port {port.full_name} ({port.direction}put)",
                    {m: "method" for m in methods}, "method")


def value_member(value: Any, name: str) -> Any:
    """``value.name`` on a plain value: ``size`` of a sequence, a field of a struct."""
    if isinstance(value, (np.ndarray, list, tuple, str)):
        if name in ("size", "capacity"):
            return Method(name, lambda: len(value))
        raise not_found(name, describe(value), {"size": "method", "capacity": "method"}, "method")
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        names = [f.name for f in dataclasses.fields(value)]
        if name in names:
            return getattr(value, name)
        raise not_found(name, type(value).__name__, {n: "field" for n in names}, "field")
    raise LookupFailed(f"{describe(value)} has no member '{name}'")


def member(obj: Any, name: str) -> Any:
    """``obj.name`` for whatever ``obj`` is."""
    if isinstance(obj, Service):
        return service_member(obj, name)
    if isinstance(obj, Port):
        return port_member(obj, name)
    return value_member(obj, name)


def first_segment(name: str, scope: dict[str, Any], builtins: dict[str, Any],
                  deployer: TaskContext) -> Any:
    """The first name of a path: variable, constant, builtin, then the deployer's own
    name, operations, services, peers, properties and ports."""
    if name in scope:
        return scope[name]
    if name in CONSTANTS:
        return CONSTANTS[name]
    if name in builtins:
        return builtins[name]
    if name == deployer.name:
        return deployer
    if name in deployer.operations:
        return Bound(deployer.operations[name], deployer, name)
    for table in (deployer.services, deployer.peers):
        if name in table:
            return table[name]
    if name in deployer.properties:
        return deployer.property(name)
    if name in deployer.ports:
        return deployer.ports[name]
    candidates: Iterable[str] = [*scope, *CONSTANTS, *builtins, deployer.name, *deployer.operations,
                                 *deployer.services, *deployer.peers, *deployer.properties]
    hint = suggest(name, candidates)
    if name in SERVICE_HINTS:
        hint = f" (load the service first: {SERVICE_HINTS[name]})"
    raise LookupFailed(f"unknown name '{name}'{hint}")


def kind_of(obj: Any) -> str:
    """What a resolved object is, for "X is a port, not callable" messages."""
    if isinstance(obj, TaskContext):
        return f"the component {obj.name}"
    if isinstance(obj, Service):
        return f"the service {obj.full_name}"
    if isinstance(obj, Port):
        return f"the {obj.direction}put port {obj.full_name}"
    if isinstance(obj, PropertySlot):
        return f"the property {obj.owner.name}.{obj.name}"
    return describe(obj)
