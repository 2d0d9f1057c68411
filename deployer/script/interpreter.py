"""The interpreter: runs parsed deployment scripts against a deployer component."""
from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from deployer.core.component import TaskContext
from deployer.core.errors import DeployerError
from deployer.core.types import describe

from . import ast, values
from .errors import ScriptError, Source
from .evaluate import Evaluator
from .parser import parse
from .resolve import CALLABLES, Method, kind_of


class Scope(dict):
    """The variables of one script: name -> value, with declared types and constants."""

    def __init__(self) -> None:
        super().__init__()
        self.types: dict[str, str] = {}
        self.consts: set[str] = set()


@dataclasses.dataclass
class _Frame:
    source: Source
    scope: Scope
    directory: Path


class _Break(Exception):
    """Unwinds to the innermost loop."""


@dataclasses.dataclass
class Continuation:
    """The rest of a script after a top-level ``waitForInterrupt()`` (``run_file(...,
    pause_at_wait=True)``): the deployment runs in between, then ``resume`` goes on."""
    interpreter: "Interpreter"
    frame: _Frame
    rest: list

    def resume(self) -> "Continuation | None":
        """Run the rest of the script; a later top-level wait pauses it again."""
        return self.interpreter._continue(self)


def _is_wait(stmt: ast.Node) -> bool:
    """A top-level ``waitForInterrupt()`` (or without parentheses)."""
    if not isinstance(stmt, ast.ExprStmt):
        return False
    e = stmt.expr
    if isinstance(e, ast.Call) and not e.args:
        e = e.func
    return isinstance(e, ast.Name) and e.name == "waitForInterrupt"


class Interpreter(Evaluator):
    """Runs scripts against ``deployer``: its operations are the script verbs, its
    services (os, print, ros, ...) and peers (the loaded components) are names.

    ``on_wait`` is called by ``waitForInterrupt()``: the deployer runs the engine there.
    """

    #: A while/for loop running more iterations than this is stopped with an error.
    max_iterations = 1_000_000
    #: Statements and loop iterations one script run may take in all (nested loops
    #: multiply: three of 1 000 would be 10^9 steps); beyond it the script stops. One
    #: capped loop takes about 2M steps; 3M end an endless script within seconds.
    max_steps = 3_000_000
    #: How deep runScript may nest (a script that runs itself stops here).
    max_include_depth = 16

    def __init__(self, deployer: TaskContext, on_wait: Callable[[], None] | None = None) -> None:
        self.deployer = deployer
        self.on_wait = on_wait
        #: The top-level scope: run_file, run_text and eval_statement share it.
        self.variables = Scope()
        self._frames: list[_Frame] = []
        self._lenient: ast.Node | None = None  # the statement whose False is a value, not a failure
        self._steps = 0  # statements and iterations of the current top-level run (max_steps)
        self._run_script_fn = Method("runScript", self._run_script, 1, 1, usage="runScript(path)")
        self.builtins: dict[str, Any] = {
            "runScript": self._run_script_fn,
            "waitForInterrupt": Method("waitForInterrupt", self._wait),
            "array": Method("array", values.make_array, 0, None, usage="array(a, b, ...) or array(n[, value])"),
            "ints": Method("ints", values.make_ints, 0, None, usage="ints(a, b, ...) or ints(n)"),
            "strings": Method("strings", values.make_strings, 0, None, usage='strings("a", ...) or strings(n)'),
            "ConnPolicy": Method("ConnPolicy", values.make_policy, 0, None),
            "double": Method("double", values.to_double, 1, 1, usage="double(x)"),
            "int": Method("int", values.to_int, 1, 1, usage="int(x)"),
        }

    # -- public API --------------------------------------------------------------------
    @property
    def current_dir(self) -> Path:
        """The directory of the running script: relative paths in it start here."""
        return self._frames[-1].directory if self._frames else Path(".")

    def run_file(self, path: str | Path, fresh_scope: bool = False,
                 pause_at_wait: bool = False) -> Continuation | None:
        """Run a script file (in the top-level scope unless ``fresh_scope``).

        With ``pause_at_wait``, a top-level ``waitForInterrupt()`` ends the call and the
        rest of the script comes back as a Continuation (a wait inside a block or loop
        still calls ``on_wait``)."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ScriptError(f"cannot read script: {getattr(exc, 'strerror', None) or exc}",
                              str(path), 1, 1) from None
        return self.run_text(text, str(path), fresh_scope, pause_at_wait)

    def run_text(self, text: str, filename: str = "<string>", fresh_scope: bool = False,
                 pause_at_wait: bool = False) -> Continuation | None:
        """Run script text; ``filename`` names it in errors and anchors relative paths."""
        directory = Path(".") if filename.startswith("<") else Path(filename).parent
        program = parse(text, filename)
        frame = _Frame(Source(filename, text), Scope() if fresh_scope else self.variables, directory)
        if not pause_at_wait:
            self._body(program.body, frame)
            return None
        return self._continue(Continuation(self, frame, list(program.body)))

    def _continue(self, cont: Continuation) -> Continuation | None:
        body = cont.rest
        for i, stmt in enumerate(body):
            if _is_wait(stmt):
                self._body(body[:i], cont.frame)
                return Continuation(self, cont.frame, body[i + 1:])
        self._body(body, cont.frame)
        return None

    def _body(self, body: list, frame: _Frame) -> Any:
        """Run ``body`` in ``frame``; return the last statement's value. The step budget
        starts again with each top-level frame."""
        self._frames.append(frame)
        if len(self._frames) == 1:
            self._steps = 0
        try:
            result = None
            for stmt in body:
                result = self._exec(stmt)
            return result
        finally:
            self._frames.pop()

    def eval_statement(self, text: str, filename: str = "<console>") -> Any:
        """Run one statement or expression in the top-level scope and return its value.

        The last statement's value is returned even when it is False (the console shows
        it); a False call statement before it fails as in a script.
        """
        return self._run(text, filename, self.variables, Path("."), lenient_last=True)

    # -- running -----------------------------------------------------------------------
    def _run(self, text: str, filename: str, scope: Scope, directory: Path,
             lenient_last: bool = False) -> Any:
        program = parse(text, filename)
        saved = self._lenient
        if lenient_last and program.body:
            self._lenient = program.body[-1]
        try:
            return self._body(program.body, _Frame(Source(filename, text), scope, directory))
        finally:
            self._lenient = saved

    def _run_script(self, path: Any) -> bool:
        if not isinstance(path, str):
            raise DeployerError(f"runScript expects a file name string, got {describe(path)}")
        if len(self._frames) > self.max_include_depth:
            raise DeployerError(f"runScript nested more than {self.max_include_depth} deep "
                                "(does a script run itself?)")
        target = Path(path)
        if not target.is_absolute():
            target = self.current_dir / target
        try:
            text = target.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise DeployerError(f"cannot read script {target}: "
                                f"{getattr(exc, 'strerror', None) or exc}") from None
        # Orocos scripts share components and services, not variables: a fresh scope
        self._run(text, str(target), Scope(), target.parent)
        return True

    def _wait(self) -> bool:
        if self.on_wait is not None:
            self.on_wait()
        elif "waitForInterrupt" in self.deployer.operations:
            self.deployer.operations["waitForInterrupt"]()
        return True

    # -- statements --------------------------------------------------------------------
    def _exec(self, stmt: ast.Node) -> Any:
        """Execute one statement; runtime errors become ScriptErrors at its position."""
        self._steps += 1
        if self._steps > self.max_steps:
            err = self._err(stmt, f"the script ran more than {self.max_steps:,} statements and "
                                  "loop iterations in all (nested loops multiply): stopped, as an "
                                  "endless loop would be")
            err.final = True  # no try statement catches it
            raise err
        try:
            return self._dispatch(stmt)
        except (ScriptError, _Break):
            raise
        except DeployerError as exc:
            raise self._err(stmt, str(exc)) from exc
        except RecursionError:
            raise self._err(stmt, "expression nested too deeply") from None
        except Exception as exc:  # a bug or an odd value: report it, never escape raw
            raise self._err(stmt, f"{type(exc).__name__}: {exc}") from exc

    def _dispatch(self, stmt: ast.Node) -> Any:
        if isinstance(stmt, ast.ExprStmt):
            return self._expr_statement(stmt, stmt.expr)
        if isinstance(stmt, ast.Assign):
            return self._assign(stmt)
        if isinstance(stmt, ast.VarDecl):
            return self._declare(stmt)
        if isinstance(stmt, ast.If):
            if self._condition(stmt.cond, "the condition of 'if'"):
                return self._exec(stmt.then)
            return self._exec(stmt.else_) if stmt.else_ is not None else None
        if isinstance(stmt, ast.While):
            return self._loop(stmt, None, stmt.cond, None, stmt.body)
        if isinstance(stmt, ast.For):
            return self._loop(stmt, stmt.init, stmt.cond, stmt.step, stmt.body)
        if isinstance(stmt, ast.Block):
            for s in stmt.body:
                self._exec(s)
            return None
        if isinstance(stmt, ast.Break):
            raise _Break()
        if isinstance(stmt, ast.Try):
            try:
                return self._exec(stmt.body)
            except ScriptError as exc:
                if getattr(exc, "final", False):
                    raise
                return self._exec(stmt.handler) if stmt.handler is not None else None
        raise self._err(stmt, f"cannot execute {type(stmt).__name__}")

    def _loop(self, node: ast.Node, init: ast.Node | None, cond: ast.Node | None,
              step: ast.Node | None, body: ast.Node) -> None:
        if init is not None:
            self._exec(init)
        count = 0
        while cond is None or self._condition(cond, "the loop condition"):
            count += 1
            if count > self.max_iterations:
                raise self._err(node, f"loop ran more than {self.max_iterations} iterations "
                                      "(an endless loop?)")
            try:
                self._exec(body)
            except _Break:
                return
            if step is not None:
                self._exec(step)

    def _expr_statement(self, stmt: ast.Node, expr: ast.Node) -> Any:
        """A call statement returning exactly False fails, as in the Orocos deployer."""
        if isinstance(expr, ast.Call):
            func = self._resolve(expr.func)
            args = [values.copy_value(self._eval(a)) for a in expr.args]
        elif isinstance(expr, (ast.Name, ast.Attr)):
            func, args = self._resolve(expr), []
        else:
            return self._eval(expr)
        if not isinstance(func, CALLABLES):
            if isinstance(expr, ast.Call):
                raise self._err(expr, f"{ast.dotted(expr.func)} is {kind_of(func)}, not an operation")
            return self._as_value(func, expr)
        target = func.component
        if isinstance(getattr(target, "last_error", None), str):
            target.last_error = ""  # so a stale reason is never reported for this call
        result = self._invoke(expr, func, args)
        failed = result is False or (isinstance(result, np.bool_) and not result)
        if failed and stmt is not self._lenient:
            path = ast.dotted(expr.func if isinstance(expr, ast.Call) else expr)
            message = f"{path}({'...' if args else ''}) failed"
            reason = getattr(target, "last_error", "")
            raise self._err(stmt, f"{message}: {reason}" if isinstance(reason, str) and reason else message)
        return result

    def _declare(self, stmt: ast.VarDecl) -> Any:
        what = f"variable '{stmt.name}'"
        if stmt.args is not None:
            args = [self._eval(a) for a in stmt.args]
            ctor = {"array": "array", "ints": "ints", "strings": "strings",
                    "ConnPolicy": "ConnPolicy"}.get(values.TYPE_NAMES[stmt.type])
            if ctor is not None:
                value = self._invoke(stmt, self.builtins[ctor], args)
            elif len(args) == 1:
                value = values.convert(stmt.type, args[0], what)
            else:
                raise self._err(stmt, f"var {stmt.type} {stmt.name}(...) takes one value, got {len(args)}")
        elif stmt.init is not None:
            value = values.convert(stmt.type, self._eval(stmt.init), what)
        else:
            value = values.default(stmt.type)
        scope = self._frames[-1].scope
        scope[stmt.name] = value
        scope.types[stmt.name] = values.TYPE_NAMES[stmt.type]
        if stmt.const:
            scope.consts.add(stmt.name)
        else:
            scope.consts.discard(stmt.name)
        return value
