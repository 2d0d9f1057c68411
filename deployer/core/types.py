"""The one registry of value types: every type a port, a property or a script variable can
carry, by its RTT name, with its default and how a written value becomes one."""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields, is_dataclass
from typing import Any

import numpy as np

from . import msgs
from .errors import PropertyTypeError, not_found


@dataclass(frozen=True)
class TypeInfo:
    """What the runtime knows of one value type: its default, and, for the types a
    property or a script variable may have, how a written value becomes one."""
    name: str
    default: Callable[[], Any]
    sized: bool = False  # a vector whose length matters to a reader (core/samples.py)
    #: ``coerce(value, what)``: the value as this type (a fresh copy of a container), or
    #: PropertyTypeError naming ``what``; None for message types, which are not written
    #: by scripts.
    coerce: Callable[[Any, str], Any] | None = None


_REGISTRY: dict[str, TypeInfo] = {}
_ALIASES: dict[str, str] = {}
#: How scripts and properties spell the value types (``var array x``, ``Property("array")``)
#: -> the spelling a value of it has (``float`` is a double).
SCRIPT_TYPES: dict[str, str] = {}
#: The value types a property may have (not ConnPolicy, a script's value only).
PROPERTY_TYPES: list[str] = []


def register_type(name: str, default: Callable[[], Any], sized: bool = False,
                  aliases: tuple[str, ...] = (), coerce: Callable[[Any, str], Any] | None = None,
                  script: tuple[str, ...] = (), property_type: bool = True) -> TypeInfo:
    """Register a value type under its RTT name (and aliases such as the ROS package path);
    ``script``: how scripts spell it, the first the value's own spelling; ``property_type``:
    whether a property may have it."""
    info = TypeInfo(name, default, sized, coerce)
    _REGISTRY[name] = info
    for alias in aliases:
        _ALIASES[alias] = name
    for spelling in script:
        SCRIPT_TYPES[spelling] = script[0]
    if script and property_type:
        PROPERTY_TYPES.append(script[0])
    return info


def lookup_type(name: str) -> TypeInfo:
    """Return the TypeInfo for a type name or alias; raise with suggestions if unknown."""
    name = _ALIASES.get(name, name)
    try:
        return _REGISTRY[name]
    except KeyError:
        raise not_found("type", name, "the type registry", [*_REGISTRY, *_ALIASES]) from None


def coerce(type_name: str, value: Any, what: str) -> Any:
    """``value`` as a value of ``type_name`` (a property's or variable's type), or
    PropertyTypeError naming ``what`` and what was expected."""
    info = lookup_type(type_name)
    if info.coerce is None:
        raise PropertyTypeError(f"{what}: {type_name} is a message type, not a value type")
    try:
        return info.coerce(value, what)
    except PropertyTypeError as exc:   # say the type as the caller named it (array, not doubles)
        if type_name != info.name:
            raise PropertyTypeError(str(exc).replace(f"expects {info.name},", f"expects {type_name},", 1)) from None
        raise


def describe(value: Any) -> str:
    """A short human description of a value's type and size, for error messages."""
    if isinstance(value, (bool, np.bool_)):
        return f"bool {bool(value)}"
    if isinstance(value, (int, np.integer)):
        return f"int {value}"
    if isinstance(value, (float, np.floating)):
        return f"double {value}"
    if isinstance(value, str):
        return f"string {str(value)!r}"
    if isinstance(value, (list, tuple, np.ndarray)):
        # the element that is not a number, so that "1e308" read as a string shows
        odd = [v for v in value if not _is_number(v)][:1]
        return f"a list of {len(value)} elements" + (f" (one is {describe(odd[0])})" if odd else "")
    return type(value).__name__


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def _is_integral(v: Any) -> bool:
    return _is_number(v) and float(v).is_integer()


def _value_type(name: str, accept: Callable[[Any], bool], convert: Callable[[Any], Any],
                default: Callable[[], Any], aliases: tuple[str, ...] = (), sized: bool = False,
                script: tuple[str, ...] = ()) -> None:
    def coerce_(value: Any, what: str) -> Any:
        if accept(value):
            return convert(value)
        raise PropertyTypeError(f"{what} expects {name}, got {describe(value)}")
    register_type(name, default, sized, aliases, coerce_, script=script or (name,))


def is_sequence(v: Any) -> bool:
    """True for a list, a tuple or an array (a vector value)."""
    return isinstance(v, (list, tuple, np.ndarray))


def entries(k: int) -> str:
    """``1 entry``, ``3 entries``."""
    return f"{k} entr{'y' if k == 1 else 'ies'}"


def shown(v: Any) -> str:
    """A vector as the messages show it: ``[1, 2.5, 'a']`` (the first six entries)."""
    items = list(np.asarray(v).tolist()) if not isinstance(v, list) else v
    text = ", ".join(f"{x:g}" if isinstance(x, float) else repr(x) if isinstance(x, str) else str(x)
                     for x in items[:6])
    return "[" + text + (", ..." if len(items) > 6 else "") + "]"


# the script and property types; a sample on a port of type doubles is a float vector
_value_type("double", _is_number, float, float, aliases=("float",), script=("double", "float"))
_value_type("int", _is_integral, int, int)
_value_type("uint", lambda v: _is_integral(v) and v >= 0, int, int)
_value_type("bool", lambda v: isinstance(v, (bool, np.bool_)), bool, bool)
_value_type("string", lambda v: isinstance(v, str), str, str)
# a scalar for a size-1 array is unambiguous (RTT promotes nothing)
_value_type("doubles", lambda v: _is_number(v) or (is_sequence(v) and all(_is_number(x) for x in v)),
            lambda v: np.array([float(v)]) if _is_number(v) else np.array(v, dtype=float),
            lambda: np.zeros(0), aliases=("array", "std::vector<double>"), sized=True, script=("array",))
_value_type("ints", lambda v: is_sequence(v) and all(_is_integral(x) for x in v), lambda v: [int(x) for x in v], list)
_value_type("strings", lambda v: isinstance(v, (list, tuple)) and all(isinstance(x, str) for x in v), list, list)


def all_finite(x: Any) -> bool:
    """True when every entry of a sample of doubles is finite (no NaN, no inf).

    Equal to ``bool(np.isfinite(x).all())``, several times faster on the short vectors
    of a control loop (numpy's reductions cost microseconds a call): components check
    every sample they receive.
    """
    if isinstance(x, np.ndarray) and x.dtype.kind == "f":
        return all(map(math.isfinite, x.tolist() if x.ndim == 1 else x.ravel().tolist()))
    return bool(np.isfinite(x).all())


def type_names() -> list[str]:
    """All registered type names."""
    return sorted(_REGISTRY)


for _cls, _ros in [
    (msgs.EncoderMsg, "soem_beckhoff_drivers/EncoderMsg"),
    (msgs.AnalogMsg, "soem_beckhoff_drivers/AnalogMsg"),
    (msgs.DigitalMsg, "soem_beckhoff_drivers/DigitalMsg"),
    (msgs.Bool, "std_msgs/Bool"),
    (msgs.Float64, "std_msgs/Float64"),
    (msgs.Float32, "std_msgs/Float32"),
    (msgs.Float32MultiArray, "std_msgs/Float32MultiArray"),
    (msgs.UInt8MultiArray, "std_msgs/UInt8MultiArray"),
    (msgs.Twist, "geometry_msgs/Twist"),
    (msgs.Odometry, "nav_msgs/Odometry"),
    (msgs.JointState, "sensor_msgs/JointState"),
    (msgs.DiagnosticArray, "diagnostic_msgs/DiagnosticArray"),
]:
    register_type(_ros, _cls, aliases=(_cls.__name__,))


def flatten(prefix: str, value: Any) -> list[tuple[str, float]]:
    """Flatten a sample into (column, number) pairs for CSV recording.

    Vectors become ``prefix[i]``, message fields ``prefix.field``; strings are dropped.
    """
    if isinstance(value, (bool, np.bool_)):
        return [(prefix, float(value))]
    if isinstance(value, (int, float, np.integer, np.floating)):
        return [(prefix, float(value))]
    if isinstance(value, (list, tuple, np.ndarray)):
        out: list[tuple[str, float]] = []
        for i, v in enumerate(value):
            out.extend(flatten(f"{prefix}[{i}]", v))
        return out
    if is_dataclass(value):
        out = []
        for f in fields(value):
            out.extend(flatten(f"{prefix}.{f.name}", getattr(value, f.name)))
        return out
    return []
