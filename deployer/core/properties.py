"""Properties: typed configuration values of a component, declared once on the class."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import PropertyTypeError

#: Script-level property types and the Python values they hold.
PROPERTY_TYPES = ("double", "int", "uint", "bool", "string", "array", "strings", "ints")


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def _is_integral(v: Any) -> bool:
    return _is_number(v) and float(v).is_integer()


def coerce(type_name: str, value: Any, what: str) -> Any:
    """Convert ``value`` to ``type_name`` or raise PropertyTypeError naming ``what``."""
    def refuse() -> PropertyTypeError:
        return PropertyTypeError(f"{what} expects {type_name}, got {describe(value)}")

    if type_name == "double":
        if _is_number(value):
            return float(value)
        raise refuse()
    if type_name in ("int", "uint"):
        if _is_integral(value) and not (type_name == "uint" and value < 0):
            return int(value)
        raise refuse()
    if type_name == "bool":
        if isinstance(value, (bool, np.bool_)):
            return bool(value)
        raise refuse()
    if type_name == "string":
        if isinstance(value, str):
            return value
        raise refuse()
    if type_name == "array":
        if isinstance(value, (list, tuple, np.ndarray)) and all(_is_number(v) for v in value):
            return np.array(value, dtype=float)
        if _is_number(value):  # RTT promotes nothing; but a scalar for a size-1 array is unambiguous
            return np.array([float(value)])
        raise refuse()
    if type_name == "ints":
        if isinstance(value, (list, tuple, np.ndarray)) and all(_is_integral(v) for v in value):
            return [int(v) for v in value]
        raise refuse()
    if type_name == "strings":
        if isinstance(value, (list, tuple)) and all(isinstance(v, str) for v in value):
            return list(value)
        raise refuse()
    raise PropertyTypeError(f"{what}: unknown property type '{type_name}'")


def describe(value: Any) -> str:
    """A short human description of a value's type and size, for error messages."""
    if isinstance(value, (bool, np.bool_)):
        return f"bool {bool(value)}"
    if isinstance(value, (int, np.integer)):
        return f"int {value}"
    if isinstance(value, (float, np.floating)):
        return f"double {value}"
    if isinstance(value, str):
        return f"string {value!r}"
    if isinstance(value, (list, tuple, np.ndarray)):
        return f"a list of {len(value)} elements"
    return type(value).__name__


@dataclass
class Property:
    """Declare a property on a component class.

    ``Property("array", [1.0], "gain per element", unit="-")`` as a class attribute makes
    ``self.<attr>`` a plain instance attribute holding the coerced value, and exposes it to
    scripts under ``name`` (default: the attribute name) and any ``aliases``.
    """
    type: str
    default: Any = None
    doc: str = ""
    unit: str = ""
    name: str = ""
    aliases: tuple[str, ...] = ()
    attr: str = ""

    def __post_init__(self) -> None:
        if self.type not in PROPERTY_TYPES:
            raise ValueError(f"unknown property type {self.type!r}; one of {PROPERTY_TYPES}")

    def __set_name__(self, owner: type, attr: str) -> None:
        self.attr = attr
        if not self.name:
            self.name = attr

    def initial(self) -> Any:
        """The default, coerced (a fresh copy for mutable types)."""
        if self.default is None:
            return {"double": 0.0, "int": 0, "uint": 0, "bool": False, "string": "",
                    "array": np.zeros(0), "strings": [], "ints": []}[self.type]
        return coerce(self.type, self.default, f"default of property '{self.name}'")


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
        """Coerce and store ``value``; raise PropertyTypeError with the expected type."""
        what = f"property {self.owner.name}.{self.name}"
        pinned = getattr(self.owner, "pinned", None)
        if pinned and self.name in pinned:
            value = pinned[self.name]  # a command-line --set wins over the scripts
        setattr(self.owner, self.decl.attr, coerce(self.decl.type, value, what))

    def pin(self, value: Any) -> None:
        """Set ``value`` and keep it: later writes (from scripts) are replaced by it."""
        self.owner.pinned[self.name] = coerce(self.decl.type, value, f"property {self.owner.name}.{self.name}")
        self.set(value)
