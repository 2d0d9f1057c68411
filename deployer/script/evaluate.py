"""Expression evaluation: values, name resolution, calls and assignment (the interpreter's base)."""
from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from deployer.core.errors import DeployerError, LookupFailed, suggest
from deployer.core.properties import PropertySlot
from deployer.core.types import coerce, describe
from deployer.core.service import Service

from . import ast, values
from .errors import ScriptError
from .resolve import CALLABLES, Bound, Method, first_segment, kind_of, member, property_of

if TYPE_CHECKING:
    from deployer.core.component import TaskContext

    from .interpreter import Scope, _Frame


class Evaluator:
    """Evaluates expressions in the innermost frame; errors become ScriptErrors at the node."""

    deployer: "TaskContext"
    builtins: dict[str, Any]
    _frames: list["_Frame"]
    _run_script_fn: Method

    @property
    def current_file(self) -> str:
        """The file name of the script running now ('' when none runs)."""
        return self._frames[-1].source.filename if self._frames else ""

    def _err(self, node: ast.Node, message: str) -> ScriptError:
        return self._frames[-1].source.error(message, node.line, node.col)

    def _condition(self, node: ast.Node, what: str) -> bool:
        value = self._eval(node)
        try:
            return values.as_bool(value, what)
        except DeployerError as exc:
            raise self._err(node, str(exc)) from None

    # -- assignments ----------------------------------------------------------------
    def _assign(self, stmt: ast.Assign) -> Any:
        value = self._eval(stmt.value)
        target = stmt.target
        if isinstance(target, ast.Name):
            return self._assign_variable(target, value)
        if isinstance(target, ast.Attr):
            return self._assign_member(target, value)
        return self._assign_element(target, value)

    def _assign_variable(self, target: ast.Name, value: Any) -> Any:
        scope, name = self._frames[-1].scope, target.name
        if name not in scope:
            if name in values.CONSTANTS or name in self.builtins:
                raise self._err(target, f"cannot assign to '{name}': it is a constant")
            raise self._err(target, f"unknown variable '{name}'{suggest(name, scope)}: "
                                    f"declare it first with 'var TYPE {name} = ...'")
        if name in scope.consts:
            raise self._err(target, f"cannot assign to constant '{name}'")
        type_name = scope.types.get(name) or values.type_of(scope[name])
        if type_name in values.TYPE_NAMES:
            value = values.convert(type_name, value, f"variable '{name}'")
        scope[name] = value
        return value

    def _assign_member(self, target: ast.Attr, value: Any) -> Any:
        parent = self._resolve(target.obj)
        if isinstance(parent, Service):
            try:
                obj = property_of(parent, target.name)
            except DeployerError as exc:
                raise self._err(target, str(exc)) from None
            if not isinstance(obj, PropertySlot):
                raise self._err(target, f"cannot assign to {ast.dotted(target)}: it is "
                                        f"{kind_of(obj)}, not a property")
            obj.set(values.copy_value(value))
            return value
        if isinstance(parent, PropertySlot):
            raise self._err(target, f"cannot assign to a field of {kind_of(parent)}")
        parent = self._as_value(parent, target.obj)
        if not (dataclasses.is_dataclass(parent) and not isinstance(parent, type)):
            raise self._err(target, f"cannot assign to {ast.dotted(target)}: "
                                    f"{describe(parent)} has no fields")
        old = self._lookup(target, parent, target.name)
        what = f"field {ast.dotted(target)}"
        kind = values.type_of(old)
        scalar = kind in ("double", "int", "bool", "string", "array", "ConnPolicy")
        new = values.convert(kind, value, what) if scalar else values.copy_value(value)
        setattr(parent, target.name, new)
        return new

    def _assign_element(self, target: ast.Index, value: Any) -> Any:
        holder = self._resolve(target.obj)
        container = holder.get() if isinstance(holder, PropertySlot) else self._as_value(holder, target.obj)
        if isinstance(holder, PropertySlot):
            container = values.copy_value(container)  # set() below validates the whole value
        index = self._index(target, container)
        what = f"element {ast.dotted(target.obj)}[{index}]"
        if isinstance(container, np.ndarray):
            container[index] = coerce("double", value, what)
        elif isinstance(container, list):
            kind = "string" if all(isinstance(v, str) for v in container) else "int"
            container[index] = coerce(kind, value, what)
        else:
            raise self._err(target, f"cannot assign to an element of {describe(container)}")
        if isinstance(holder, PropertySlot):
            holder.set(container)
        return value

    # -- expressions -------------------------------------------------------------------
    def _eval(self, node: ast.Node) -> Any:
        """The value of an expression."""
        if isinstance(node, ast.Literal):
            return node.value
        if isinstance(node, (ast.Name, ast.Attr)):
            return self._as_value(self._resolve(node), node)
        if isinstance(node, ast.Call):
            func = self._resolve(node.func)
            if not isinstance(func, CALLABLES):
                raise self._err(node, f"{ast.dotted(node.func)} is {kind_of(func)}, not an operation")
            return self._invoke(node, func, [values.copy_value(self._eval(a)) for a in node.args])
        if isinstance(node, ast.Index):
            container = self._eval(node.obj)
            index = self._index(node, container)
            item = container[index]
            return float(item) if isinstance(container, np.ndarray) else item
        if isinstance(node, ast.Binary):
            return self._binary(node)
        if isinstance(node, ast.Unary):
            operand = self._eval(node.operand)
            return self._guard(node, values.unary, node.op, operand)
        if isinstance(node, ast.Ternary):
            branch = node.then if self._condition(node.cond, "the condition of '?'") else node.else_
            return self._eval(branch)
        raise self._err(node, f"cannot evaluate {type(node).__name__}")

    def _binary(self, node: ast.Binary) -> Any:
        # a long chain (a + b + c ... parses left-deep) is folded in a loop, not by
        # recursion: a flat sum of 500 terms is not nesting and must not hit the stack
        chain = [node]
        while isinstance(chain[-1].left, ast.Binary) and chain[-1].left.op not in ("&&", "||") \
                and chain[-1].op not in ("&&", "||"):
            chain.append(chain[-1].left)
        first = chain[-1]
        if first.op in ("&&", "||"):
            value = self._logical(first)
        else:
            value = self._guard(first, values.binary, first.op, self._eval(first.left), self._eval(first.right))
        for n in reversed(chain[:-1]):
            value = self._guard(n, values.binary, n.op, value, self._eval(n.right))
        return value

    def _logical(self, node: ast.Binary) -> Any:
        left = self._condition(node.left, f"the left side of '{node.op}'")
        if left == (node.op == "||"):
            return left
        return self._condition(node.right, f"the right side of '{node.op}'")

    def _guard(self, node: ast.Node, fn: Callable[..., Any], *args: Any) -> Any:
        try:
            return fn(*args)
        except DeployerError as exc:
            raise self._err(node, str(exc)) from None

    def _index(self, node: ast.Index, container: Any) -> int:
        index = self._eval(node.index)
        if not values.is_int(index):
            raise self._err(node.index, f"an index must be an int, got {describe(index)}")
        if not isinstance(container, (np.ndarray, list, tuple, str)):
            raise self._err(node, f"{describe(container)} cannot be indexed")
        if not 0 <= index < len(container):
            raise self._err(node.index, f"index {index} out of range: {ast.dotted(node.obj)} "
                                        f"has {len(container)} elements")
        return int(index)

    def _resolve(self, node: ast.Node) -> Any:
        """What a name path designates (a port, property slot, operation, value ...)."""
        if isinstance(node, ast.Name):
            frame = self._frames[-1]
            return self._lookup(node, None, node.name, frame.scope)
        if isinstance(node, ast.Attr):
            parent = self._resolve(node.obj)
            if isinstance(parent, (PropertySlot, *CALLABLES)):
                parent = self._as_value(parent, node.obj)
            return self._lookup(node, parent, node.name)
        return self._eval(node)

    def _lookup(self, node: ast.Node, parent: Any, name: str, scope: Scope | None = None) -> Any:
        try:
            if scope is not None:
                return first_segment(name, scope, self.builtins, self.deployer)
            return member(parent, name)
        except LookupFailed as exc:
            raise self._err(node, str(exc)) from None

    def _as_value(self, obj: Any, node: ast.Node) -> Any:
        """A property's value; an operation or method named without '()' is called."""
        if isinstance(obj, PropertySlot):
            return obj.get()
        if isinstance(obj, CALLABLES):
            return self._invoke(node, obj, [])
        return obj

    def _invoke(self, node: ast.Node, func: Bound | Method, args: list[Any]) -> Any:
        path = func.path
        try:
            return func(*args)
        except ScriptError as exc:
            if func is self._run_script_fn:
                exc.included_from.append((self.current_file, node.line, node.col))
            raise
        except DeployerError as exc:
            raise self._err(node, str(exc)) from exc
        except RecursionError:
            raise
        except Exception as exc:  # the callee's bug is reported, never escapes raw
            raise self._err(node, f"{path} raised {type(exc).__name__}: {exc}") from exc
