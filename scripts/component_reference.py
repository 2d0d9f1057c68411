#!/usr/bin/env python3
"""Generate docs/components/reference.md from the registered components' declarations.

    python scripts/component_reference.py            # rewrite docs/components/reference.md
    python scripts/component_reference.py --check    # exit 1 when the file is out of date
    python scripts/component_reference.py -o -       # print the reference instead

Every type registered by an installed component library (the packages announced in the
``deployer.components`` entry-point group: blocks, sergio) gets its summary, its declared
properties, ports and operations, the rest of its class docstring (where a component
describes the ports and properties it makes at configure) and, for such a type, what
configure makes with the default properties. Nothing is written by hand, so the reference
cannot drift from the code: tests/scripts/test_component_reference.py checks it.
"""
from __future__ import annotations

import argparse
import functools
import inspect
import logging
import re
import sys
from collections.abc import Iterable
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

import numpy as np

from deployer.core import Input, Property, TaskContext, component_types
from deployer.core.operations import Operation

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUTPUT = ROOT / "docs" / "components" / "reference.md"
#: The entry-point group through which component libraries announce themselves.
LIBRARY_GROUP = "deployer.components"

#: Namespaces in the order the TU/e interface page lists them; any other follows, sorted.
NAMESPACE_ORDER = ("SOURCES", "MATH", "FILTERS", "SOEM", "SUPERVISORY", "ROS", "SERGIOCUSTOM",
                   "soem_master", "Signal")

#: Words in a class's source that show it makes ports, properties or services at run time
#: (at configure, or in an operation such as Supervisor.AddBodyPart).
_DYNAMIC_MARKERS = ("add_input(", "add_output(", "add_property(", "provides(", "dynamic.",
                    ".bind(self)")

_RETURN_TYPES = {"bool": "bool", "int": "int", "float": "double", "str": "string",
                 "list[str]": "strings", "None": ""}


# -- formatting helpers ---------------------------------------------------------------------
def no_html(text: str) -> str:
    """``<`` outside code spans escaped, so ``out<k>`` is not read as an HTML tag."""
    parts = re.split(r"(`+[^`]*`+)", text)
    return "".join(p if i % 2 else p.replace("<", "&lt;") for i, p in enumerate(parts))


def cell(text: Any) -> str:
    """Text safe inside a Markdown table cell."""
    return no_html(" ".join(str(text).split()).replace("|", "\\|"))


def paragraphs(doc: str | None) -> list[str]:
    """A docstring's paragraphs, dedented, each with its own line breaks."""
    text = inspect.cleandoc(doc or "")
    return [p.strip("\n") for p in text.split("\n\n") if p.strip()]


def one_line(text: str) -> str:
    return " ".join(text.split())


def format_default(kind: str, value: Any) -> str:
    """A property default as a script would write it."""
    if kind == "bool":
        return "true" if value else "false"
    if kind == "string":
        return f'"{value}"'
    if kind == "double":
        return repr(float(value))
    if kind in ("int", "uint"):
        return str(int(value))
    if kind == "array":
        return "[" + ", ".join(repr(float(v)) for v in np.asarray(value, dtype=float)) + "]"
    if kind == "ints":
        return "[" + ", ".join(str(int(v)) for v in value) + "]"
    if kind == "strings":
        return "[" + ", ".join(f'"{v}"' for v in value) + "]"
    return str(value)


def anchor(type_name: str) -> str:
    return type_name.replace("::", "-").lower()


# -- one component type ---------------------------------------------------------------------
def operations_of(cls: type) -> list[tuple[str, str, str]]:
    """(name, signature, description) of every ``@operation`` of ``cls`` (not TaskContext's)."""
    out: list[tuple[str, str, str]] = []
    seen: set[str] = set()
    for klass in cls.__mro__:
        if klass is TaskContext:
            break
        for attr, fn in vars(klass).items():
            if attr in seen or not (callable(fn) and hasattr(fn, "__operation__")):
                continue
            seen.add(attr)
            name, doc = fn.__operation__
            first = paragraphs(fn.__doc__)
            if first and one_line(first[0]).startswith(doc):
                doc = one_line(first[0])  # the whole first sentence, not its first line only
            signature = Operation(name, functools.partial(fn, None), cls.type_name).signature()
            returns = inspect.signature(fn).return_annotation
            if returns is not inspect.Signature.empty:
                shown = _RETURN_TYPES.get(returns if isinstance(returns, str) else
                                          getattr(returns, "__name__", ""), None)
                if shown:
                    signature = f"{shown} {signature}"
            out.append((name, signature, doc))
    return out


def makes_interface_at_run_time(cls: type) -> bool:
    """True when the class (or a base below TaskContext) creates ports/properties/services."""
    for klass in cls.__mro__:
        if klass is TaskContext:
            return False
        try:
            source = inspect.getsource(klass)
        except (OSError, TypeError):
            continue
        if any(m in source for m in _DYNAMIC_MARKERS):
            return True
    return False


def size_text(cls: type, size: Any, props: set[str]) -> str:
    if size is None:
        return ""
    if isinstance(size, str):
        return f"`{size}`" if size in props else "set at configure"
    return str(size)


def render_type(type_name: str, cls: type) -> list[str]:
    """The Markdown section of one component type."""
    decl = cls.declarations()
    paras = paragraphs(cls.__doc__)
    summary = no_html(one_line(paras[0])) if paras else "(no docstring)"
    lines = [f'<a id="{anchor(type_name)}"></a>', f"### `{type_name}`", "", summary, "",
             f"*{cls.__module__}.{cls.__name__}*", ""]

    props: list[Property] = decl["properties"]
    if props:
        lines += ["| property | type | default | unit | description |", "|---|---|---|---|---|"]
        for p in props:
            name = f"`{p.name}`" + (" (alias " + ", ".join(f"`{a}`" for a in p.aliases) + ")"
                                    if p.aliases else "")
            lines.append(f"| {name} | {p.type} | `{cell(format_default(p.type, p.initial()))}` | "
                         f"{cell(p.unit)} | {cell(p.doc)} |")
        lines.append("")
    names = {p.name for p in props}
    if decl["ports"]:
        lines += ["| port | direction | type | event | size | description |", "|---|---|---|---|---|---|"]
        for port in decl["ports"]:
            inp = isinstance(port, Input)
            lines.append(f"| `{port.name}` | {'in' if inp else 'out'} | {port.type} | "
                         f"{'yes' if inp and port.event else ''} | "
                         f"{size_text(cls, port.size, names)} | {cell(port.doc)} |")
        lines.append("")
    ops = operations_of(cls)
    if ops:
        lines += ["| operation | description |", "|---|---|"]
        for _, signature, doc in ops:
            lines.append(f"| `{cell(signature)}` | {cell(doc)} |")
        lines.append("")
    if not (props or decl["ports"] or ops):
        lines += ["No declared properties, ports or operations.", ""]
    rest = paras[1:]
    if rest:
        lines += ["**Notes** (from the class docstring):", ""]
        for para in rest:
            lines += [no_html(para), ""]
    if makes_interface_at_run_time(cls):
        lines += ["**Made at run time**: this type makes further ports, properties or services "
                  "at configure (their number depends on properties) or in an operation; the "
                  "notes and the property descriptions say which.", ""]
        made = probe(cls)
        if made:
            lines += ["With the default properties, configure makes " + made + ".", ""]
    return lines


def _short(type_name: str) -> str:
    return type_name.removeprefix("soem_beckhoff_drivers/")


def _ports_text(ports: Iterable[Any]) -> str:
    return ", ".join(f"`{p.name}` ({p.direction}, {_short(p.type)}"
                     + (", event" if getattr(p, "event", False) else "") + ")" for p in ports)


def probe(cls: type) -> str:
    """What configure with the default properties adds to an instance ('' if it refuses)."""
    previous = logging.root.manager.disable
    logging.disable(logging.CRITICAL)  # a refusal or the simulated bus's notice is not news here
    try:
        comp = cls("Probe")
        ports, props, services = set(comp.ports), set(comp.properties), set(comp.services)
        if not comp.configure():
            return ""
        parts = []
        new_ports = [p for n, p in comp.ports.items() if n not in ports]
        if new_ports:
            parts.append("ports " + _ports_text(new_ports))
        new_props = [s for n, s in comp.properties.items() if n not in props]
        if new_props:
            parts.append("properties " + ", ".join(f"`{s.name}` ({s.type})" for s in new_props))
        groups: dict[str, list[str]] = {}
        for name, svc in comp.services.items():
            if name not in services:
                groups.setdefault(_ports_text(svc.ports.values()) or "no ports", []).append(name)
        if groups:
            parts.append("services " + "; ".join(", ".join(f"`{n}`" for n in names) + ": " + text
                                                 for text, names in groups.items()))
        comp.cleanup()
        return "; ".join(parts)
    except Exception:  # a type that cannot even be probed simply gets no example
        return ""
    finally:
        logging.disable(previous)


# -- the whole reference --------------------------------------------------------------------
def ordered(types: dict[str, type]) -> list[tuple[str, list[str]]]:
    """(namespace, [type names]) in the page's order, names sorted within a namespace."""
    groups: dict[str, list[str]] = {}
    for name in types:
        groups.setdefault(name.split("::")[0], []).append(name)
    rank = {ns: i for i, ns in enumerate(NAMESPACE_ORDER)}
    spaces = sorted(groups, key=lambda ns: (rank.get(ns, len(rank)), ns))
    return [(ns, sorted(groups[ns])) for ns in spaces]


def library_types() -> dict[str, type]:
    """The registered types that come from the installed component libraries (entry-point
    group ``deployer.components``), not those a test or a user module registered."""
    packages = {ep.value.split(".")[0] for ep in entry_points(group=LIBRARY_GROUP)}
    return {name: cls for name, cls in component_types().items()
            if cls.__module__.split(".")[0] in packages}


def lifecycle_operations() -> Iterable[str]:
    return TaskContext("reference").operations


def render(types: dict[str, type] | None = None) -> str:
    """The reference of ``types`` (default: every type of the installed libraries) as Markdown."""
    types = library_types() if types is None else types
    groups = ordered(types)
    lines = [
        "# Component reference",
        "",
        "Generated by `python scripts/component_reference.py` from the registered components'",
        "declarations (`TaskContext.declarations()`) and class docstrings: do not edit by hand;",
        "`tests/scripts/test_component_reference.py` fails when this file is out of date. The",
        "family pages beside it (`sources.md`, `filters.md`, ...) explain behaviour and where",
        "ours differs from the real library.",
        "",
        "Properties are set before `configure`; ports and properties made at configure (their",
        "number depends on properties) are set or connected after it. A port size names the",
        "property that holds it. Every component also has RTT's lifecycle operations: "
        + ", ".join(f"`{op}`" for op in lifecycle_operations()) + ".",
        "",
        "| type | summary |",
        "|---|---|",
    ]
    for _, names in groups:
        for name in names:
            paras = paragraphs(types[name].__doc__)
            lines.append(f"| [`{name}`](#{anchor(name)}) | {cell(one_line(paras[0]) if paras else '')} |")
    lines.append("")
    for ns, names in groups:
        lines += [f"## {ns}", ""]
        for name in names:
            lines += render_type(name, types[name])
    return "\n".join(lines).rstrip("\n") + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write (or check, or print) the component reference; returns the exit status."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("-o", "--output", default=str(DEFAULT_OUTPUT),
                   help="file to write, '-' for standard output (default: %(default)s)")
    p.add_argument("--check", action="store_true",
                   help="write nothing; exit 1 when the file differs from what would be generated")
    args = p.parse_args(argv)
    text = render()
    if args.output == "-":
        sys.stdout.write(text)
        return 0
    out = Path(args.output)
    if args.check:
        current = out.read_text(encoding="utf-8") if out.exists() else ""
        if current != text:
            print(f"{out} is out of date: run python scripts/component_reference.py", file=sys.stderr)
            return 1
        return 0
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text, encoding="utf-8")
    print(f"wrote {out} ({text.count(chr(10) + '### ')} component types)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
