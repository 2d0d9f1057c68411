"""Script values: types, defaults, constructors, operators and C++-like formatting.

double is a Python float, int an int, bool a bool, string a str, array a 1-D numpy
float array, strings a list of str, ints a list of int, ConnPolicy the core dataclass.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from deployer.core.activity import PRIORITIES, SCHEDULERS
from deployer.core.errors import DeployerError, PropertyTypeError
from deployer.core.ports import ConnPolicy
from deployer.core.types import SCRIPT_TYPES, coerce, describe, lookup_type

#: Script type names accepted after ``var``, mapped to the type they hold (the registry's,
#: deployer/core/types.py).
TYPE_NAMES = SCRIPT_TYPES

#: Global constant names every script sees.
CONSTANTS: dict[str, Any] = {
    "DATA": ConnPolicy.DATA, "BUFFER": ConnPolicy.BUFFER,
    "CIRCULAR_BUFFER": ConnPolicy.CIRCULAR_BUFFER, "UNSYNC": ConnPolicy.UNSYNC,
    "LOCKED": ConnPolicy.LOCKED, "LOCK_FREE": ConnPolicy.LOCK_FREE,
    **PRIORITIES, **SCHEDULERS,
}

#: Guards so a runaway script fails instead of exhausting memory.
MAX_ELEMENTS = 1_000_000
MAX_STRING = 1_000_000
INT_LIMIT = 2 ** 63  # C++ would wrap silently; reporting the overflow is kinder


def is_number(v: Any) -> bool:
    """True for int and double values (a bool is not a number here)."""
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def is_int(v: Any) -> bool:
    """True for int values (not bool, not double)."""
    return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))


def default(type_name: str) -> Any:
    """The value of ``var TYPE x`` without an initial value."""
    return lookup_type(TYPE_NAMES[type_name]).default()


def convert(type_name: str, value: Any, what: str) -> Any:
    """``value`` as a fresh value of script type ``type_name`` (copies arrays, lists, structs)."""
    return coerce(TYPE_NAMES[type_name], value, what)


def type_of(value: Any) -> str:
    """The script type name of a value (for variables set from Python, and messages)."""
    if isinstance(value, (bool, np.bool_)):
        return "bool"
    if is_int(value):
        return "int"
    if is_number(value):
        return "double"
    if isinstance(value, str):
        return "string"
    if isinstance(value, np.ndarray):
        return "array"
    if isinstance(value, ConnPolicy):
        return "ConnPolicy"
    if isinstance(value, (list, tuple)):
        return "strings" if value and all(isinstance(v, str) for v in value) else "ints"
    return type(value).__name__


def copy_value(value: Any) -> Any:
    """A copy of a mutable value, so a callee cannot alias a script variable."""
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, list):
        return list(value)
    if isinstance(value, ConnPolicy):
        return dataclasses.replace(value)
    return value


# -- constructors --------------------------------------------------------------------------
def _count(n: Any, what: str) -> int:
    if not 0 <= n <= MAX_ELEMENTS:
        raise DeployerError(f"{what}: size {n} out of range (0 to {MAX_ELEMENTS})")
    return int(n)


def _construct(kind: str, element: Any, args: tuple[Any, ...], empty: Any) -> list[Any] | None:
    """RTT's order for a sequence constructor: the values themselves when every argument
    already is an ``element`` (no conversion), else ``(size)``, else ``(size, value)``;
    None when none of the three fits. So ``ints(3)`` is ``[3]`` but ``array(3)`` is three
    zeros (3 is an int, not a double), and ``strings(2)`` two empty strings."""
    if args and all(element(a) for a in args):
        return list(args)
    if len(args) == 1 and is_int(args[0]):
        return [empty] * _count(args[0], f"{kind}(size)")
    if len(args) == 2 and is_int(args[0]) and (element(args[1]) or (kind == "array" and is_number(args[1]))):
        return [args[1]] * _count(args[0], f"{kind}(size, value)")
    return None


def _is_double(v: Any) -> bool:
    return isinstance(v, (float, np.floating))


def make_array(*args: Any) -> np.ndarray:
    """``array(a, b, ...)`` (doubles: those values), ``array(n)`` (an int: n zeros),
    ``array(n, v)`` (n copies of v), ``array(OTHER)`` (a copy), ``array()``; ints where
    doubles are expected (``array(1, 2, 3)``) are taken as the values, the one reading."""
    if len(args) == 1 and isinstance(args[0], (np.ndarray, list, tuple)):
        return convert("array", args[0], "array(other)")
    made = _construct("array", _is_double, args, 0.0)
    if made is not None:
        return np.array(made, dtype=float)
    if not all(is_number(a) for a in args):
        bad = next(a for a in args if not is_number(a))
        raise PropertyTypeError(f"array(...) expects doubles, a size, or a size and a double; "
                                f"got {describe(bad)}")
    return np.array([float(a) for a in args], dtype=float)


def make_ints(*args: Any) -> list[int]:
    """``ints(a, b, ...)``: those ints, so ``ints(3)`` is ``[3]`` and ``ints(2, 5)`` is
    ``[2, 5]`` (the values come first, as in RTT); ``ints(OTHER)`` copies; ``ints()`` is
    empty; whole doubles (``ints(2.0)``) are taken as the values."""
    if len(args) == 1 and isinstance(args[0], (np.ndarray, list, tuple)):
        return convert("ints", args[0], "ints(other)")
    made = _construct("ints", is_int, args, 0)
    if made is not None:
        return [_check_int(int(v)) for v in made]
    return convert("ints", list(args), "ints(...)")


def make_strings(*args: Any) -> list[str]:
    """``strings("a", ...)`` (those values), ``strings(n)`` (n empty strings),
    ``strings(n, "s")`` (n copies), ``strings(OTHER)`` (a copy), ``strings()``."""
    if len(args) == 1 and isinstance(args[0], (list, tuple)):
        return convert("strings", args[0], "strings(other)")
    made = _construct("strings", lambda v: isinstance(v, str), args, "")
    if made is not None:
        return made
    return convert("strings", list(args), "strings(...)")


def make_policy(*args: Any) -> ConnPolicy:
    """``ConnPolicy()``: a DATA, lock-free connection (set fields afterwards)."""
    if args:
        raise DeployerError(f"ConnPolicy() takes no arguments, got {len(args)}; "
                            "set fields instead: cp.type = BUFFER; cp.size = 10")
    return ConnPolicy()


def to_double(value: Any) -> float:
    """``double(x)``: an int or double as a double."""
    return float(coerce("double", value, "double(x)"))


def to_int(value: Any) -> int:
    """``int(x)``: a number truncated toward zero, as a C++ cast."""
    if not is_number(value) or not math.isfinite(value):
        raise PropertyTypeError(f"int(x) expects a finite number, got {describe(value)}")
    return _check_int(int(value))


# -- formatting and operators --------------------------------------------------------------
def to_string(value: Any) -> str:
    """Format like C++ iostream (``1.5``, ``3``, ``1e-07``); bools as true/false."""
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if is_int(value):
        return str(int(value))
    if is_number(value):
        return "%g" % float(value)
    if isinstance(value, (np.ndarray, list, tuple)):
        return "[" + ", ".join(to_string(v) for v in value) + "]"
    return str(value)


def _check_int(v: int) -> int:
    if not -INT_LIMIT <= v < INT_LIMIT:
        raise DeployerError("integer overflow (beyond 64 bits)")
    return v


def _kind(v: Any) -> str:
    return type_of(v)


def binary(op: str, a: Any, b: Any) -> Any:
    """Apply a binary operator (not ``&&``/``||``, which short-circuit in the interpreter)."""
    if op == "+" and (isinstance(a, str) or isinstance(b, str)):
        out = to_string(a) + to_string(b)
        if len(out) > MAX_STRING:
            raise DeployerError(f"string longer than {MAX_STRING} characters")
        return out
    if op in ("==", "!="):
        equal = _equal(a, b)
        return equal if op == "==" else not equal
    if is_number(a) and is_number(b):
        return _arith(op, a, b)
    if op in ("<", "<=", ">", ">=") and isinstance(a, str) and isinstance(b, str):
        return _compare(op, a, b)
    raise PropertyTypeError(f"operator '{op}' cannot combine {_kind(a)} and {_kind(b)}")


def _equal(a: Any, b: Any) -> bool:
    if is_number(a) and is_number(b):
        return bool(a == b)
    seq = (np.ndarray, list, tuple)
    if isinstance(a, seq) and isinstance(b, seq):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    if type_of(a) != type_of(b):
        raise PropertyTypeError(f"cannot compare {_kind(a)} with {_kind(b)}")
    return bool(a == b)


def _compare(op: str, a: Any, b: Any) -> bool:
    return {"<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[op]


def _arith(op: str, a: Any, b: Any) -> Any:
    if op in ("<", "<=", ">", ">="):
        return bool(_compare(op, a, b))
    if is_int(a) and is_int(b):
        a, b = int(a), int(b)
        if op in ("/", "%") and b == 0:
            raise DeployerError(f"integer {'division' if op == '/' else 'modulo'} by zero")
        if op == "/":  # C++ truncates toward zero, Python floors
            q = abs(a) // abs(b)
            return _check_int(q if (a >= 0) == (b > 0) else -q)
        if op == "%":
            return _check_int(a - b * int(binary("/", a, b)))
        return _check_int({"+": a + b, "-": a - b, "*": a * b}[op])
    x, y = float(a), float(b)
    if op == "/":
        if y == 0.0:  # IEEE, as the C++ double division would give
            return math.nan if x == 0.0 or math.isnan(x) else math.copysign(math.inf, x) * math.copysign(1.0, y)
        return x / y
    if op == "%":
        return math.fmod(x, y) if y != 0.0 and math.isfinite(x) else math.nan
    return {"+": x + y, "-": x - y, "*": x * y}[op]


def unary(op: str, v: Any) -> Any:
    """Apply ``-``, ``+`` or ``!``."""
    if op == "!":
        if not isinstance(v, (bool, np.bool_)):
            raise PropertyTypeError(f"operator '!' expects bool, got {describe(v)}")
        return not v
    if not is_number(v):
        raise PropertyTypeError(f"unary '{op}' expects a number, got {describe(v)}")
    if is_int(v):
        return _check_int(-int(v) if op == "-" else int(v))
    return -float(v) if op == "-" else float(v)


def as_bool(v: Any, what: str) -> bool:
    """``v`` as a condition; anything but a bool is an error (the language is typed)."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    raise PropertyTypeError(f"{what} must be a bool, got {describe(v)}")
