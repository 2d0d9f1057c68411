"""Parameter files of the physical models: load YAML, apply dotted overrides, return plain values.

A parameter file is a YAML mapping whose leaves are entries
``name: {value: ..., unit: ..., source: ...}`` (optionally ``choices: [...]`` for a
string). Mappings without a ``value`` key are groups; a leaf is addressed by its dotted
path, e.g. ``drive.stiffness``. Every physical number of ``sergio.models`` lives in such a
file, with the unit and where the number comes from (thesis section, real script, or
"chosen: ... because ...").
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Mapping

import numpy as np
import yaml

#: Where the package's default parameter files live.
PARAMS_DIR = Path(__file__).resolve().parent.parent / "params"


class ParameterError(ValueError):
    """A parameter file or an override is malformed or names an unknown parameter."""


@dataclass(frozen=True)
class Entry:
    """One parameter: its value (float, numpy array or string) and its documentation."""
    value: Any
    unit: str
    source: str
    choices: tuple[str, ...] = ()


@dataclass
class Params(Mapping[str, Any]):
    """Flat, read-only view of a parameter file: ``params["drive.stiffness"]`` is a float.

    Numbers come back as ``float``, lists as ``numpy`` float arrays (a fresh copy per
    access, so a model cannot change the shared values by accident), strings and bools
    as they are.
    """
    path: str
    entries: dict[str, Entry] = field(default_factory=dict)

    def __getitem__(self, key: str) -> Any:
        try:
            value = self.entries[key].value
        except KeyError:
            raise KeyError(_unknown_message(key, self.entries, self.path)) from None
        return value.copy() if isinstance(value, np.ndarray) else value

    def __iter__(self) -> Iterator[str]:
        return iter(self.entries)

    def __len__(self) -> int:
        return len(self.entries)

    def unit(self, key: str) -> str:
        """The unit of parameter ``key``."""
        return self.entries[key].unit

    def source(self, key: str) -> str:
        """Where the value of ``key`` comes from."""
        return self.entries[key].source

    def group(self, prefix: str) -> dict[str, Any]:
        """The parameters below ``prefix.`` as ``{rest_of_name: value}``."""
        p = prefix.rstrip(".") + "."
        return {k[len(p):]: self[k] for k in self.entries if k.startswith(p)}

    def table(self) -> str:
        """A Markdown table of every parameter (name, value, unit, source)."""
        rows = ["| parameter | value | unit | source |", "|---|---|---|---|"]
        for k, e in self.entries.items():
            v = e.value.tolist() if isinstance(e.value, np.ndarray) else e.value
            rows.append(f"| `{k}` | {v} | {e.unit} | {e.source} |")
        return "\n".join(rows)


def _unknown_message(key: str, known: Mapping[str, Any], path: str) -> str:
    close = difflib.get_close_matches(key, list(known), n=3, cutoff=0.5)
    if not close:  # a bare leaf name ("stiffness") should still point to its dotted path
        leaf = key.rsplit(".", 1)[-1]
        close = [k for k in known if k.rsplit(".", 1)[-1] == leaf][:3]
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    return f"unknown parameter '{key}' in {path}{hint}"


def _number_text(value: str) -> float | None:
    """YAML 1.1 reads ``1e-3`` (no dot) as text; such text is still a number here."""
    try:
        return float(value)
    except ValueError:
        return None


def _convert(value: Any, where: str) -> Any:
    if isinstance(value, str):
        number = _number_text(value)
        return value if number is None else number
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, (list, tuple, np.ndarray)):
        try:
            return np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(f"{where}: value {value!r} is not a list of numbers") from None
    raise ParameterError(f"{where}: value {value!r} is neither a number, a list of numbers, "
                         f"a bool nor a string")


def _flatten(node: Mapping[str, Any], prefix: str, path: str, out: dict[str, Entry]) -> None:
    for name, item in node.items():
        key = f"{prefix}{name}"
        if not isinstance(item, Mapping):
            raise ParameterError(f"{path}: '{key}' must be a group or "
                                 f"{{value: ..., unit: ..., source: ...}}, got {item!r}")
        if "value" in item:
            missing = [f for f in ("unit", "source") if f not in item]
            if missing:
                raise ParameterError(f"{path}: parameter '{key}' lacks {', '.join(missing)}")
            choices = tuple(str(c) for c in item.get("choices", ()))
            value = _convert(item["value"], f"{path}: parameter '{key}'")
            if choices and value not in choices:
                raise ParameterError(f"{path}: parameter '{key}' is {value!r}, "
                                     f"not one of {', '.join(choices)}")
            out[key] = Entry(value, str(item["unit"]), str(item["source"]), choices)
        else:
            _flatten(item, key + ".", path, out)


def _override(entry: Entry, key: str, value: Any, path: str) -> Entry:
    where = f"override '{key}' of {path}"
    old = entry.value
    if isinstance(value, str) and not isinstance(old, str):
        # the deployer's --set hands over text: "0.08", "1e-3", "[1, 2]", "true"
        number = _number_text(value)
        value = number if number is not None else yaml.safe_load(value)
    if isinstance(old, str):
        value = str(value)
        if entry.choices and value not in entry.choices:
            raise ParameterError(f"{where}: {value!r} is not one of {', '.join(entry.choices)}")
    elif isinstance(old, bool):
        if not isinstance(value, (bool, int, float)):
            raise ParameterError(f"{where}: {value!r} is not a bool")
        value = bool(value)
    else:
        value = _convert(value, where)
        if isinstance(value, bool) or isinstance(value, str):
            raise ParameterError(f"{where}: {value!r} is not a number")
        if isinstance(old, np.ndarray):
            value = np.array(value, dtype=float)
            if value.ndim == 0:
                value = np.full(old.shape, float(value))
            if value.shape != old.shape:
                raise ParameterError(f"{where}: expected {old.size} values, got {value.size}")
        elif isinstance(value, np.ndarray):
            raise ParameterError(f"{where}: expected one number, got {value.tolist()}")
        if not np.all(np.isfinite(value)):
            raise ParameterError(f"{where}: {value!r} is not finite")
    return Entry(value, entry.unit, f"override (default: {entry.source})", entry.choices)


def load_params(path: str | Path | None, default: str,
                overrides: Mapping[str, Any] | None = None) -> Params:
    """Load a parameter file and apply ``{"dotted.name": value}`` overrides on top.

    ``path`` None means the package file ``sergio/params/<default>``. An override of an
    unknown name raises ``ParameterError`` naming it and the closest known names.
    """
    p = Path(path) if path is not None else PARAMS_DIR / default
    try:
        with open(p, encoding="utf-8") as f:
            raw = yaml.safe_load(f)
    except OSError as exc:
        raise ParameterError(f"cannot read parameter file {p}: {exc.strerror}") from None
    if not isinstance(raw, Mapping):
        raise ParameterError(f"{p}: a parameter file must be a YAML mapping")
    entries: dict[str, Entry] = {}
    _flatten(raw, "", str(p), entries)
    for key, value in (overrides or {}).items():
        if key not in entries:
            raise ParameterError(_unknown_message(key, entries, str(p)))
        entries[key] = _override(entries[key], key, value, str(p))
    return Params(str(p), entries)
