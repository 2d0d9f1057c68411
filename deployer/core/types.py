"""The type registry: every value type a port or property can carry, by its RTT name."""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields, is_dataclass
from typing import Any

import numpy as np

from . import msgs
from .errors import not_found


@dataclass(frozen=True)
class TypeInfo:
    """What the runtime knows of one value type."""
    name: str
    default: Callable[[], Any]
    sized: bool = False  # a vector whose length is checked at connect time


_REGISTRY: dict[str, TypeInfo] = {}
_ALIASES: dict[str, str] = {}


def register_type(name: str, default: Callable[[], Any], sized: bool = False,
                  aliases: tuple[str, ...] = ()) -> TypeInfo:
    """Register a value type under its RTT name (and aliases such as the ROS package path)."""
    info = TypeInfo(name, default, sized)
    _REGISTRY[name] = info
    for alias in aliases:
        _ALIASES[alias] = name
    return info


def lookup_type(name: str) -> TypeInfo:
    """Return the TypeInfo for a type name or alias; raise with suggestions if unknown."""
    name = _ALIASES.get(name, name)
    try:
        return _REGISTRY[name]
    except KeyError:
        raise not_found("type", name, "the type registry", [*_REGISTRY, *_ALIASES]) from None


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


register_type("doubles", lambda: np.zeros(0), sized=True, aliases=("array", "std::vector<double>"))
register_type("double", float)
register_type("int", int)
register_type("bool", bool)
register_type("string", str)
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
