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
expression) stays a method call. A hook whose source cannot be found, or whose source
no longer compiles to the bytecode that is running (an edited file, ``super()``, a
decorator), is not specialised: the schedule calls the original.
"""
from __future__ import annotations

import ast
import copy
import functools
import inspect
import textwrap
import types
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from .ports import InputPort, NewData, NoData, OldData, OutputPort

if TYPE_CHECKING:
    from .component import TaskContext

_FLOW = {"__ND": NoData, "__OD": OldData, "__NW": NewData}


def specialise(comp: "TaskContext") -> Callable[[], None] | None:
    """``comp.update_hook`` with its port statements compiled against the current
    connections, as a bound method; None when nothing could be rewritten exactly."""
    if "update_hook" in vars(comp):  # patched on the instance: leave it alone
        return None
    fn = getattr(type(comp).update_hook, "__func__", type(comp).update_hook)
    if not isinstance(fn, types.FunctionType):
        return None
    parsed = _source(fn)
    if parsed is None:
        return None
    fdef = copy.deepcopy(parsed)
    free = fn.__code__.co_freevars
    rewriter = _PortStatements(comp, fdef.args.args[0].arg)
    fdef.body = [s for stmt in fdef.body for s in rewriter.statement(stmt)]
    if not rewriter.constants:
        return None
    ast.fix_missing_locations(fdef)
    consts = {**_FLOW, **rewriter.constants}
    code = _compile(fdef, free + tuple(consts), fn)
    if code is None:
        return None
    cells = dict(zip(free, fn.__closure__ or ()))
    closure = tuple(cells[n] if n in cells else types.CellType(consts[n]) for n in code.co_freevars)
    new = types.FunctionType(code, fn.__globals__, fn.__name__, fn.__defaults__, closure)
    return new.__get__(comp)


def _source(fn: types.FunctionType) -> ast.FunctionDef | None:
    """The definition of ``fn`` as parsed from its file, if that compiles to the code
    that runs (not for an edited file, ``super()``, a decorator)."""
    if fn.__code__ in _parsed:
        return _parsed[fn.__code__]
    fdef = None
    try:
        lines, first = inspect.getsourcelines(fn)
        tree = ast.parse(textwrap.dedent("".join(lines)))
        ast.increment_lineno(tree, first - 1)
        fdef = tree.body[0] if tree.body else None
    except (OSError, TypeError, SyntaxError):
        pass
    if not (isinstance(fdef, ast.FunctionDef) and not fdef.decorator_list and len(fdef.args.args) == 1
            and not (fdef.args.vararg or fdef.args.kwarg or fdef.args.kwonlyargs or fdef.args.posonlyargs)):
        fdef = None
    if fdef is not None:
        code = _compile(copy.deepcopy(fdef), fn.__code__.co_freevars, fn)
        if code is None or code.co_code != fn.__code__.co_code:
            fdef = None
    _parsed[fn.__code__] = fdef
    return fdef


_parsed: dict[types.CodeType, ast.FunctionDef | None] = {}


def _compile(fdef: ast.FunctionDef, outer: tuple[str, ...], fn: types.FunctionType) -> types.CodeType | None:
    """The code object of ``fdef`` compiled inside a function whose locals are ``outer``,
    so that exactly those names are its closure variables."""
    factory = ast.FunctionDef(
        name="__factory", args=ast.arguments(posonlyargs=[], args=[], kwonlyargs=[], kw_defaults=[], defaults=[]),
        body=[*(ast.Assign(targets=[ast.Name(n, ast.Store())], value=ast.Constant(None)) for n in outer),
              fdef, ast.Return(ast.Name(fdef.name, ast.Load()))],
        decorator_list=[], returns=None, type_comment=None)
    # CPython 3.11 loads methods of imported names with LOAD_ATTR, so the module's
    # imports are declared too (never run) for the copy to compile to the same bytecode
    imports = [ast.Import(names=[ast.alias(name="_", asname=n)]) for n in _imported_names(fn)]
    module = ast.Module(body=[*imports, factory], type_ignores=[])
    ast.copy_location(factory, fdef)
    ast.fix_missing_locations(module)
    try:
        top = compile(module, fn.__code__.co_filename, "exec")
    except (SyntaxError, ValueError):
        return None
    fac = next(c for c in top.co_consts if isinstance(c, types.CodeType))
    return next((c for c in fac.co_consts if isinstance(c, types.CodeType) and c.co_name == fdef.name), None)


def _imported_names(fn: types.FunctionType) -> tuple[str, ...]:
    """Names bound by an import statement in the module scope of ``fn``'s module."""
    module = inspect.getmodule(fn)
    return _module_imports(module) if module is not None else ()


@functools.lru_cache(maxsize=None)
def _module_imports(module: types.ModuleType) -> tuple[str, ...]:
    try:
        tree = ast.parse(inspect.getsource(module))
    except (OSError, TypeError, SyntaxError):
        return ()
    names: list[str] = []
    todo = list(tree.body)
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            names += [a.asname or a.name.split(".")[0] for a in node.names if a.name != "*"]
        elif not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            todo.extend(n for n in ast.iter_child_nodes(node) if isinstance(n, ast.stmt))
    return tuple(names)


class _PortStatements:
    """Rewrites the port statements of one hook's body (not of nested functions)."""

    def __init__(self, comp: "TaskContext", self_name: str) -> None:
        self.comp = comp
        self.self_name = self_name
        self.constants: dict[str, Any] = {}
        self.temps = 0

    def _temp(self, prefix: str) -> str:
        self.temps += 1
        return f"__{prefix}{self.temps}"

    def _const(self, prefix: str, value: Any) -> str:
        name = f"__{prefix}{len(self.constants)}"
        self.constants[name] = value
        return name

    def _port(self, node: ast.AST, method: str, kind: type) -> Any:
        """The port of ``self.<port>.<method>(...)``, if ``node`` is that call."""
        if not (isinstance(node, ast.Call) and not node.keywords and isinstance(node.func, ast.Attribute)
                and node.func.attr == method and isinstance(node.func.value, ast.Attribute)
                and isinstance(node.func.value.value, ast.Name) and node.func.value.value.id == self.self_name):
            return None
        port = vars(self.comp).get(node.func.value.attr)
        return port if isinstance(port, kind) else None

    def statement(self, stmt: ast.stmt) -> list[ast.stmt]:
        """``stmt`` rewritten (a list, as one statement may become several)."""
        out = None
        if isinstance(stmt, ast.Assign) and len(stmt.targets) == 1:
            port = self._port(stmt.value, "read", InputPort)
            if port is not None and not stmt.value.args:
                out = self._read(stmt.targets[0], port)
        elif isinstance(stmt, ast.Expr):
            port = self._port(stmt.value, "write", OutputPort)
            if port is not None and len(stmt.value.args) == 1 and not isinstance(stmt.value.args[0], ast.Starred):
                out = self._write(stmt.value.args[0], port)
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

    def _read(self, target: ast.expr, port: InputPort) -> tuple[list[str], dict[str, ast.expr]] | None:
        # InputPort.read for no channel or one DATA channel, as statements
        chans = port.channels
        if len(chans) > 1 or (chans and chans[0].queue is not None):
            return None
        ip, v = self._const("ip", port), self._temp("v")
        old = f"__TARGET = (__OD if {v} is not None else __ND, {v})"
        if not chans:
            return [f"{v} = {ip}.last", old], {"__TARGET": target}
        ch = self._const("ch", chans[0])
        return [f"if {ch}.new:", f"    {ch}.new = False", f"    {ip}.last = {v} = {ch}.value",
                f"    __TARGET = (__NW, {v})", "else:", f"    {v} = {ip}.last", f"    {old}"], {"__TARGET": target}

    def _write(self, value: ast.expr, port: OutputPort) -> tuple[list[str], dict[str, ast.expr]]:
        # OutputPort.write, unrolled over the connections
        op, s = self._const("op", port), self._temp("s")
        lines = [f"{s} = __VALUE", f"{op}.last = {s}"]
        for chan in port.channels:
            ch = self._const("ch", chan)
            if chan.queue is not None:
                lines.append(f"{ch}.push({s})")
                continue
            lines += [f"{ch}.value = {s}", f"{ch}.new = True"]
            if chan.input.event:
                lines.append(f"{self._const('own', chan.input.owner)}._triggered = True")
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
