"""Operations: the callable interface of a component, declared with ``@operation``."""
from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

import numpy as np

from .errors import DeployerError
from .types import coerce, describe

_HINTS = {float: "double", int: "int", bool: "bool", str: "string",
          "float": "double", "int": "int", "bool": "bool", "str": "string"}


def operation(fn: Callable | None = None, *, name: str = "", doc: str = "") -> Any:
    """Mark a method as an operation reachable from scripts (``@operation`` or
    ``@operation(name="CamelName")``)."""
    def mark(f: Callable) -> Callable:
        f.__operation__ = (name or f.__name__, doc or (f.__doc__ or "").strip().split("\n")[0])
        return f
    return mark(fn) if fn is not None else mark


class Operation:
    """A bound operation of one component or service, with argument checking."""

    def __init__(self, name: str, fn: Callable, owner_name: str, doc: str = "") -> None:
        self.name = name
        self.fn = fn
        self.owner_name = owner_name
        self.doc = doc
        sig = inspect.signature(fn)
        self.params = [p for p in sig.parameters.values()
                       if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
        self.varargs = any(p.kind == p.VAR_POSITIONAL for p in sig.parameters.values())

    def signature(self) -> str:
        """``name(type a, type b)`` as the console shows it."""
        def show(p: inspect.Parameter) -> str:
            hint = _HINTS.get(p.annotation, "") if p.annotation is not p.empty else ""
            return f"{hint} {p.name}".strip()
        return f"{self.name}({', '.join(show(p) for p in self.params)})"

    def __call__(self, *args: Any) -> Any:
        required = [p for p in self.params if p.default is p.empty]
        if len(args) < len(required) or (len(args) > len(self.params) and not self.varargs):
            raise DeployerError(
                f"operation {self.owner_name}.{self.name} takes {len(required)}"
                + (f" to {len(self.params)}" if len(self.params) != len(required) else "")
                + f" arguments, got {len(args)}: {self.signature()}")
        converted = []
        for p, a in zip(self.params, args):
            hint = _HINTS.get(p.annotation) if p.annotation is not p.empty else None
            if hint:
                a = coerce(hint, a, f"argument '{p.name}' of {self.owner_name}.{self.name}")
            elif isinstance(a, list) and a and all(isinstance(v, float) for v in a):
                a = np.array(a)
            converted.append(a)
        converted.extend(args[len(self.params):])
        return self.fn(*converted)


__all__ = ["operation", "Operation", "describe"]
