"""Reading and writing component properties: Orocos ``.cpf`` XML files and YAML files."""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .core.component import TaskContext
from .core.errors import DeployerError

_CPF_SIMPLE = {"double": float, "float": float, "long": int, "ulong": int, "int": int, "uint": int,
               "short": int, "char": str, "string": str}
_ARRAY_TYPES = {"array": "array", "strings": "strings", "ints": "ints"}
_WRITE_TYPE = {"double": "double", "int": "long", "uint": "ulong", "bool": "boolean", "string": "string"}


def _simple_value(el: ET.Element, path: Path) -> Any:
    typ = el.get("type", "string")
    text = (el.findtext("value") or "").strip()
    try:
        if typ == "boolean":
            if text.lower() not in ("1", "0", "true", "false"):
                raise ValueError(text)
            return text.lower() in ("1", "true")
        return _CPF_SIMPLE.get(typ, str)(text)
    except ValueError:
        raise DeployerError(f"{path}: property '{el.get('name')}' of type {typ} has value {text!r}") from None


def read_cpf(path: Path) -> dict[str, Any]:
    """Property name -> value from an Orocos ``.cpf`` file (arrays become lists)."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        line, col = exc.position
        raise DeployerError(f"{path}:{line}:{col + 1}: not a valid property file: {exc.msg}") from None
    out: dict[str, Any] = {}
    for el in root:
        name = el.get("name")
        if not name:
            continue
        if el.tag == "simple":
            out[name] = _simple_value(el, path)
        elif el.tag == "struct":
            out[name] = [_simple_value(e, path) for e in el if e.tag == "simple"]
    return out


def read_file(path: str | Path) -> dict[str, Any]:
    """Properties from a ``.cpf`` or YAML file."""
    path = Path(path)
    if not path.exists():
        raise DeployerError(f"property file {path} does not exist")
    if path.suffix in (".yaml", ".yml"):
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError as exc:
            raise DeployerError(f"{path}: not valid YAML: {exc}") from None
        if not isinstance(data, dict):
            raise DeployerError(f"{path}: expected a mapping of property names to values")
        return data
    return read_cpf(path)


def _coerce_for(slot_type: str, value: Any) -> Any:
    if slot_type == "array" and isinstance(value, list):
        return [float(v) for v in value]
    if slot_type == "double" and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def apply(comp: TaskContext, values: dict[str, Any], create: bool, path: Path) -> None:
    """Set ``comp``'s properties from ``values``; ``create`` adds unknown ones (loadProperties)."""
    for name, value in values.items():
        try:
            slot = comp.property(name)
        except LookupError as exc:
            if not create:
                raise DeployerError(f"{path}: {exc}") from None
            slot = comp.add_property(name, _infer_type(value), value)
            continue
        slot.set(_coerce_for(slot.type, value))


def _infer_type(value: Any) -> str:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "double"
    if isinstance(value, list):
        if all(isinstance(v, str) for v in value):
            return "strings"
        if all(isinstance(v, int) and not isinstance(v, bool) for v in value):
            return "ints"
        return "array"
    return "string"


def write_file(comp: TaskContext, path: str | Path) -> None:
    """Write every property of ``comp`` to a ``.cpf`` or YAML file."""
    path = Path(path)
    values = {n: s.get() for n, s in comp.properties.items()}
    if path.suffix in (".yaml", ".yml"):
        plain = {n: (v.tolist() if isinstance(v, np.ndarray) else v) for n, v in values.items()}
        path.write_text(yaml.safe_dump(plain, sort_keys=False))
        return
    root = ET.Element("properties")
    for name, slot in comp.properties.items():
        v = slot.get()
        if slot.type in _ARRAY_TYPES:
            el = ET.SubElement(root, "struct", name=name, type=slot.type)
            etype = {"array": "double", "strings": "string", "ints": "long"}[slot.type]
            for i, item in enumerate(v):
                sub = ET.SubElement(el, "simple", name=f"Element{i}", type=etype)
                ET.SubElement(sub, "value").text = repr(float(item)) if etype == "double" else str(item)
        else:
            el = ET.SubElement(root, "simple", name=name, type=_WRITE_TYPE.get(slot.type, "string"))
            ET.SubElement(el, "value").text = ("1" if v else "0") if slot.type == "bool" else str(v)
        if slot.decl.doc:
            ET.SubElement(el, "description").text = slot.decl.doc
    ET.indent(root)
    path.write_text('<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE properties SYSTEM "cpf.dtd">\n'
                    + ET.tostring(root, encoding="unicode") + "\n")
