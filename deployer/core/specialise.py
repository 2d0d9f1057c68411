"""Update hooks specialised to their connections: the fused schedule's port fast path.

In a graph of small blocks most of a tick goes to ``self.<port>.read()`` and
``self.<port>.write(x)``: a method call, a loop over the channels and a tuple each.
For a port with at most one DATA connection (a read) or only DATA and buffer
connections (a write) the same effect is a handful of attribute stores, so the fused
schedule runs a copy of each hook whose port statements are rewritten against the
connections of the moment; the engine rebuilds the copies whenever a connection changes.

The copy is the hook's own source, compiled with the hook's module globals, closure
cells and line numbers; only two statement forms change:

- ``TARGET = self.p.read()`` (``p`` an input port),
- ``self.p.write(EXPR)`` as a statement (``p`` an output port).

Any other use of a port (``self.ports["x"]``, a port in a list, ``read()`` inside an
expression) stays a method call, and so does every port of a subclass of the runtime's
port classes. A hook whose source cannot be found, or whose source does not compile to
the bytecode that is running (the file was edited since the import, a decorator), is
not specialised: the schedule calls the original.
"""
from __future__ import annotations

import ast
import copy
import functools
import inspect
import textwrap
import types
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from .ports import InputPort, NewData, NoData, OldData, OutputPort

if TYPE_CHECKING:
    from .component import TaskContext

_FLOW = {"__ND": NoData, "__OD": OldData, "__NW": NewData}

#: A constant of a specialised hook, found again on any component of the same shape:
#: ("port", attr), ("channel", attr, j) or ("owner", attr, j) of ``comp.<attr>``.
Recipe = tuple


def specialise(comp: "TaskContext") -> Callable[[], None] | None:
    """``comp.update_hook`` with its port statements compiled against the current
    connections, as a bound method; None when nothing could be rewritten exactly.

    The compiled code depends only on the hook and on the shape of the component's
    connections (how many channels each port has, which are buffers, which end in an
    event port), so it is compiled once per shape and every component of that shape
    gets its own closure cells: rebuilding a schedule costs microseconds a component.
    """
    # never vars(comp): CPython 3.11 keeps an instance's attributes inline until its
    # __dict__ is asked for, and every attribute access is slower after that
    fn = getattr(type(comp).update_hook, "__func__", type(comp).update_hook)
    bound = getattr(comp, "update_hook", None)
    if not (isinstance(fn, types.FunctionType) and getattr(bound, "__func__", None) is fn):
        return None  # not a plain method, or patched on the instance: leave it alone
    found = _source(fn)
    if found is None:
        return None
    key = (fn.__code__, _shape(comp, found[2]))
    if key not in _compiled:
        _compiled[key] = _rewrite(fn, comp)
    entry = _compiled[key]
    if entry is None:
        return None
    code, recipes = entry
    cells = dict(zip(fn.__code__.co_freevars, fn.__closure__ or ()))
    closure = tuple(cells[n] if n in cells else types.CellType(_resolve(comp, recipes[n]))
                    for n in code.co_freevars)
    return types.FunctionType(code, fn.__globals__, fn.__name__, fn.__defaults__, closure).__get__(comp)


def _shape(comp: "TaskContext", attrs: tuple[str, ...]) -> tuple:
    """What the rewritten statements depend on: per port attribute, its channels' kinds."""
    shape = []
    for attr in attrs:
        p = getattr(comp, attr, None)
        if type(p) in (InputPort, OutputPort):  # a subclass may override read or write
            shape.append((attr, type(p).__name__, tuple((ch.queue is None, ch.input.event) for ch in p.channels)))
        else:
            shape.append((attr, None, ()))
    return tuple(shape)


def _resolve(comp: "TaskContext", recipe: Recipe) -> Any:
    if recipe[0] == "value":
        return recipe[1]
    port = getattr(comp, recipe[1])
    if recipe[0] == "port":
        return port
    chan = port.channels[recipe[2]]
    return chan if recipe[0] == "channel" else chan.input.owner


def _rewrite(fn: types.FunctionType, comp: "TaskContext") -> tuple[types.CodeType, dict[str, Recipe]] | None:
    """The hook's code with its port statements rewritten for ``comp``'s shape, and how to
    find each constant it closes over; None when there is nothing to rewrite exactly."""
    fdef = _definition(fn)
    if fdef is None:
        return None
    rewriter = _PortStatements(comp, fdef.args.args[0].arg)
    fdef.body = [s for stmt in fdef.body for s in rewriter.statement(stmt)]
    if not rewriter.recipes:
        return None
    recipes: dict[str, Recipe] = {**{n: ("value", v) for n, v in _FLOW.items()}, **rewriter.recipes}
    code = _compile(fdef, fn.__code__.co_freevars + tuple(recipes), fn)
    return None if code is None else (code, recipes)


def _definition(fn: types.FunctionType) -> ast.FunctionDef | None:
    """A fresh parse of ``fn``'s definition from its file (see ``_source``)."""
    found = _source(fn)
    return None if found is None else _parse_definition(found[0], found[1])  # type: ignore[return-value]


def _source(fn: types.FunctionType) -> tuple[str, int, tuple[str, ...]] | None:
    """(source, first line, attributes X of its ``self.X.read()``/``self.X.write(...)``
    calls) of ``fn``, if the source compiles to the code that runs (not for an edited
    file, a decorator, or a signature other than (self))."""
    if fn.__code__ not in _sources:
        _sources[fn.__code__] = _checked_source(fn)
    return _sources[fn.__code__]


def _checked_source(fn: types.FunctionType) -> tuple[str, int, tuple[str, ...]] | None:
    # the definition is found in the module's own parse (tokenising the function's lines,
    # as inspect.getsource does, costs more than the rest together)
    module = _module(fn)
    code = fn.__code__
    node = _find_def(module.tree, code.co_firstlineno, code.co_name) if module is not None else None
    if node is None or node.decorator_list or len(node.args.args) != 1 or (
            node.args.vararg or node.args.kwarg or node.args.kwonlyargs or node.args.posonlyargs):
        return None
    found = ("".join(module.lines[node.lineno - 1:node.end_lineno]), node.lineno)
    fdef = _parse_definition(*found)
    if not isinstance(fdef, ast.FunctionDef):
        return None
    me = fdef.args.args[0].arg
    attrs = tuple(dict.fromkeys(
        n.func.value.attr for n in ast.walk(fdef)
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute) and n.func.attr in ("read", "write")
        and isinstance(n.func.value, ast.Attribute) and isinstance(n.func.value.value, ast.Name)
        and n.func.value.value.id == me))
    compiled = _compile(fdef, code.co_freevars, fn)
    return (*found, attrs) if compiled is not None and compiled.co_code == code.co_code else None


def _parse_definition(text: str, first: int) -> ast.stmt | None:
    # blank lines in front put every node on its line in the file, without a walk to move them
    tree = ast.parse("\n" * (first - 1) + textwrap.dedent(text))
    return tree.body[0] if tree.body else None


_sources: dict[types.CodeType, tuple[str, int, tuple[str, ...]] | None] = {}
_compiled: dict[tuple, tuple[types.CodeType, dict[str, Recipe]] | None] = {}


def _compile(fdef: ast.FunctionDef, outer: tuple[str, ...], fn: types.FunctionType) -> types.CodeType | None:
    """The code object of ``fdef`` compiled inside a function whose locals are ``outer``,
    so that exactly those names are its closure variables."""
    # CPython 3.11 loads methods of imported names with LOAD_ATTR, so the module's
    # imports are declared too (never run) for the copy to compile to the same bytecode
    wrapper = "".join(f"import _ as {n}\n" for n in _imported_names(fn)) + "def __factory():\n"
    wrapper += "".join(f"    {n} = None\n" for n in outer) + f"    return {fdef.name}\n"
    module = ast.parse(wrapper)
    factory = module.body[-1]
    factory.body.insert(len(factory.body) - 1, fdef)  # type: ignore[attr-defined]
    try:
        top = compile(module, fn.__code__.co_filename, "exec")
    except (SyntaxError, ValueError):
        return None
    fac = next(c for c in top.co_consts if isinstance(c, types.CodeType))
    return next((c for c in fac.co_consts if isinstance(c, types.CodeType) and c.co_name == fdef.name), None)


def _imported_names(fn: types.FunctionType) -> tuple[str, ...]:
    """Names bound by an import statement in the module scope of ``fn``'s module."""
    module = _module(fn)
    return module.imports if module is not None else ()


@dataclass(frozen=True)
class _Module:
    """A module's source lines, its parse and the names its imports bind."""
    lines: list[str]
    tree: ast.Module
    imports: tuple[str, ...]


def _find_def(tree: ast.AST, line: int, name: str) -> ast.FunctionDef | None:
    """The ``def name`` on ``line``: down through the statements whose lines contain it."""
    body = getattr(tree, "body", [])
    while body:
        for node in body:
            if isinstance(node, ast.stmt) and node.lineno <= line <= (node.end_lineno or node.lineno):
                if isinstance(node, ast.FunctionDef) and node.lineno == line and node.name == name:
                    return node
                blocks = [getattr(node, f, []) for f in ("body", "orelse", "finalbody")]
                blocks += [h.body for h in getattr(node, "handlers", [])]
                body = [s for b in blocks for s in b]
                break
        else:
            return None
    return None


def _module(fn: types.FunctionType) -> _Module | None:
    module = inspect.getmodule(fn)
    return _parse_module(module) if module is not None else None


@functools.lru_cache(maxsize=None)
def _parse_module(module: types.ModuleType) -> _Module | None:
    try:
        text = inspect.getsource(module)
        tree = ast.parse(text)
    except (OSError, TypeError, SyntaxError):
        return None
    names: list[str] = []
    todo: list[ast.AST] = list(tree.body)
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            names += [a.asname or a.name.split(".")[0] for a in node.names if a.name != "*"]
        elif not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            todo.extend(n for n in ast.iter_child_nodes(node) if isinstance(n, ast.stmt))
    return _Module(text.splitlines(keepends=True), tree, tuple(names))


class _PortStatements:
    """Rewrites the port statements of one hook's body (not of nested functions)."""

    def __init__(self, comp: "TaskContext", self_name: str) -> None:
        self.comp = comp
        self.self_name = self_name
        self.recipes: dict[str, Recipe] = {}
        self.temps = 0

    def _temp(self, prefix: str) -> str:
        self.temps += 1
        return f"__{prefix}{self.temps}"

    def _const(self, prefix: str, recipe: Recipe) -> str:
        name = f"__{prefix}{len(self.recipes)}"
        self.recipes[name] = recipe
        return name

    def _port(self, node: ast.AST, method: str, kind: type) -> tuple[str, Any] | tuple[None, None]:
        """(attribute, port) of ``self.<port>.<method>(...)``, if ``node`` is that call."""
        if not (isinstance(node, ast.Call) and not node.keywords and isinstance(node.func, ast.Attribute)
                and node.func.attr == method and isinstance(node.func.value, ast.Attribute)
                and isinstance(node.func.value.value, ast.Name) and node.func.value.value.id == self.self_name):
            return None, None
        attr = node.func.value.attr
        port = getattr(self.comp, attr, None)
        return (attr, port) if type(port) is kind else (None, None)  # not a subclass's read/write

    def statement(self, stmt: ast.stmt) -> list[ast.stmt]:
        """``stmt`` rewritten (a list, as one statement may become several)."""
        out = None
        if isinstance(stmt, ast.Assign) and len(stmt.targets) == 1:
            attr, port = self._port(stmt.value, "read", InputPort)
            if port is not None and not stmt.value.args:
                out = self._read(stmt.targets[0], attr, port)
        elif isinstance(stmt, ast.Expr):
            attr, port = self._port(stmt.value, "write", OutputPort)
            if port is not None and len(stmt.value.args) == 1 and not isinstance(stmt.value.args[0], ast.Starred):
                out = self._write(stmt.value.args[0], attr, port)
        if out is not None:
            return _expand(*out, stmt)
        if not isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            for field in ("body", "orelse", "finalbody"):
                block = getattr(stmt, field, None)
                if isinstance(block, list) and block and isinstance(block[0], ast.stmt):
                    setattr(stmt, field, [s for b in block for s in self.statement(b)])
            for handler in getattr(stmt, "handlers", []):
                handler.body = [s for b in handler.body for s in self.statement(b)]
            for case in getattr(stmt, "cases", []):
                case.body = [s for b in case.body for s in self.statement(b)]
        return [stmt]

    def _read(self, target: ast.expr, attr: str, port: InputPort) -> tuple[list[str], dict[str, ast.expr]] | None:
        # InputPort.read for no channel or one DATA channel, as statements
        chans = port.channels
        if len(chans) > 1 or (chans and chans[0].queue is not None):
            return None
        ip, v = self._const("ip", ("port", attr)), self._temp("v")
        old = f"__TARGET = (__OD if {v} is not None else __ND, {v})"
        if not chans:
            return [f"{v} = {ip}.last", old], {"__TARGET": target}
        ch = self._const("ch", ("channel", attr, 0))
        return [f"if {ch}.new:", f"    {ch}.new = False", f"    {ip}.last = {v} = {ch}.value",
                f"    __TARGET = (__NW, {v})", "else:", f"    {v} = {ip}.last", f"    {old}"], {"__TARGET": target}

    def _write(self, value: ast.expr, attr: str, port: OutputPort) -> tuple[list[str], dict[str, ast.expr]]:
        # OutputPort.write, unrolled over the connections
        op, s = self._const("op", ("port", attr)), self._temp("s")
        lines = [f"{s} = __VALUE", f"{op}.last = {s}"]
        for j, chan in enumerate(port.channels):
            ch = self._const("ch", ("channel", attr, j))
            if chan.queue is not None:
                lines.append(f"{ch}.push({s})")
                continue
            lines += [f"{ch}.value = {s}", f"{ch}.new = True"]
            if chan.input.event:
                lines.append(f"{self._const('own', ('owner', attr, j))}._triggered = True")
        lines += [f"if {op}.sinks:", f"    for __k in {op}.sinks:", f"        __k.push({s})"]
        return lines, {"__VALUE": value}


def _expand(template: list[str], nodes: dict[str, ast.expr], where: ast.stmt) -> list[ast.stmt]:
    """Parse ``template`` at the location of ``where``, with the placeholder names
    replaced by the hook's own expression nodes (their locations kept)."""
    body = ast.parse("\n".join(template)).body
    for stmt in body:
        for node in ast.walk(stmt):
            if "lineno" in node._attributes:
                ast.copy_location(node, where)

    class Fill(ast.NodeTransformer):
        def visit_Name(self, node: ast.Name) -> ast.expr:
            if node.id not in nodes:
                return node
            return copy.deepcopy(nodes[node.id])  # a target keeps its Store context
    return [Fill().visit(stmt) for stmt in body]
