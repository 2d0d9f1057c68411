"""The syntax tree of a script: small dataclasses, each with its 1-based line and column."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class Node:
    """Base of every node: where it starts in the source."""
    line: int
    col: int


# -- expressions ---------------------------------------------------------------------------
@dataclass
class Literal(Node):
    """A number, string or boolean written in the script."""
    value: Any


@dataclass
class Name(Node):
    """A bare identifier: a variable, constant, builtin, deployer operation, service or peer."""
    name: str


@dataclass
class Attr(Node):
    """``obj.name``: a service, port, property, operation, peer, method or field."""
    obj: Node
    name: str


@dataclass
class Index(Node):
    """``obj[index]``: one element of an array, ints or strings value."""
    obj: Node
    index: Node


@dataclass
class Call(Node):
    """``func(args)``."""
    func: Node
    args: list[Node]


@dataclass
class Unary(Node):
    """``-x``, ``+x`` or ``!x``."""
    op: str
    operand: Node


@dataclass
class Binary(Node):
    """``left op right`` for arithmetic, comparison and logic (``&&``/``||`` short-circuit)."""
    op: str
    left: Node
    right: Node


@dataclass
class Ternary(Node):
    """``cond ? a : b``."""
    cond: Node
    then: Node
    else_: Node


# -- statements ----------------------------------------------------------------------------
@dataclass
class VarDecl(Node):
    """``var TYPE NAME [= expr]``, ``var TYPE NAME(args)`` or ``const TYPE NAME = expr``."""
    type: str
    name: str
    init: Node | None = None
    args: list[Node] | None = None  # constructor arguments of ``var array a(3)``
    const: bool = False


@dataclass
class Assign(Node):
    """``target = value`` where target is a variable, property, element or field."""
    target: Node
    value: Node


@dataclass
class ExprStmt(Node):
    """An expression used as a statement (a call, usually)."""
    expr: Node


@dataclass
class If(Node):
    """``if cond then stmt [else stmt]``."""
    cond: Node
    then: Node
    else_: Node | None = None


@dataclass
class While(Node):
    """``while cond stmt``."""
    cond: Node
    body: Node


@dataclass
class For(Node):
    """``for (init; cond; step) stmt``; each of the three parts may be empty."""
    init: Node | None
    cond: Node | None
    step: Node | None
    body: Node


@dataclass
class Block(Node):
    """``{ stmt ... }``."""
    body: list[Node] = field(default_factory=list)


@dataclass
class Break(Node):
    """``break``: leave the innermost loop."""


@dataclass
class Try(Node):
    """``try stmt [catch stmt]``: a failure in ``stmt`` runs the handler instead of stopping."""
    body: Node
    handler: Node | None = None


@dataclass
class Program(Node):
    """A whole script."""
    filename: str = "<string>"
    body: list[Node] = field(default_factory=list)


def dotted(node: Node) -> str:
    """``Comp.service.op`` for a name path, ``<expression>`` otherwise (for messages)."""
    if isinstance(node, Name):
        return node.name
    if isinstance(node, Attr):
        return f"{dotted(node.obj)}.{node.name}"
    if isinstance(node, Index):
        return f"{dotted(node.obj)}[...]"
    if isinstance(node, Call):
        return f"{dotted(node.func)}(...)"
    return "<expression>"
