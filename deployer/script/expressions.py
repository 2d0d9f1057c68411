"""Expression parsing (precedence climbing) and the token helpers the statement parser shares."""
from __future__ import annotations

from . import ast
from .errors import ScriptError, Source
from .lexer import Token, tokenize

#: Binary operators by precedence, loosest first (C's order).
PRECEDENCE = {"||": 1, "&&": 2, "==": 3, "!=": 3, "<": 4, "<=": 4, ">": 4, ">=": 4,
              "+": 5, "-": 5, "*": 6, "/": 6, "%": 6}

#: Nesting allowed for blocks, parentheses and unary operators: deep enough for any
#: real script, shallow enough that Python's own recursion limit is never reached.
MAX_DEPTH = 60


class ExpressionParser:
    """Parses expressions from one script's tokens; errors are ScriptErrors at the token."""

    def __init__(self, source: Source) -> None:
        self.src = source
        self.tokens = tokenize(source)
        self.i = 0
        self.depth = 0

    # -- token helpers -----------------------------------------------------------------
    @property
    def tok(self) -> Token:
        """The current token."""
        return self.tokens[self.i]

    def next(self) -> Token:
        """Consume and return the current token (eof stays put)."""
        tok = self.tokens[self.i]
        if tok.kind != "eof":
            self.i += 1
        return tok

    def error(self, message: str, tok: Token | None = None) -> ScriptError:
        """A ScriptError at ``tok`` (default: the current token)."""
        tok = tok or self.tok
        return self.src.error(message, tok.line, tok.col)

    def expect_op(self, op: str, context: str = "") -> Token:
        """Consume operator ``op`` or fail with "expected 'op' <context>, found X"."""
        if not self.tok.is_op(op):
            where = f" {context}" if context else ""
            raise self.error(f"expected '{op}'{where}, found {self.tok.describe()}")
        return self.next()

    def skip_newlines(self) -> None:
        """Skip line ends (allowed before 'then', 'else', '{' and after operators)."""
        while self.tok.kind == "nl":
            self.next()

    def _nest(self, tok: Token) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise self.error(f"nesting deeper than {MAX_DEPTH} levels", tok)

    # -- expressions -------------------------------------------------------------------
    def expression(self) -> ast.Node:
        """A full expression, including ``cond ? a : b``."""
        cond = self.binary(1)
        if not self.tok.is_op("?"):
            return cond
        q = self.next()
        self._nest(q)
        self.skip_newlines()
        then = self.expression()
        self.skip_newlines()
        self.expect_op(":", f"of the '?' at {q.line}:{q.col}")
        self.skip_newlines()
        else_ = self.expression()
        self.depth -= 1
        return ast.Ternary(cond.line, cond.col, cond, then, else_)

    def binary(self, min_prec: int) -> ast.Node:
        """Binary operators by precedence climbing (left associative)."""
        left = self.unary()
        while self.tok.kind == "op" and PRECEDENCE.get(self.tok.value, 0) >= min_prec:
            op = self.next()
            self.skip_newlines()
            right = self.binary(PRECEDENCE[op.value] + 1)
            left = ast.Binary(op.line, op.col, op.value, left, right)
        return left

    def unary(self) -> ast.Node:
        """``-x``, ``+x``, ``!x`` or a postfix expression."""
        tok = self.tok
        if tok.is_op("-", "+", "!"):
            self.next()
            self._nest(tok)
            operand = self.unary()
            self.depth -= 1
            return ast.Unary(tok.line, tok.col, tok.value, operand)
        return self.postfix()

    def postfix(self) -> ast.Node:
        """A primary followed by ``.name``, ``(args)`` and ``[index]``."""
        start = self.tok  # a call is located where its whole expression starts
        node = self.primary()
        while True:
            tok = self.tok
            if tok.is_op("."):
                self.next()
                name = self.tok
                if name.kind not in ("id", "kw"):
                    raise self.error(f"expected a name after '.', found {name.describe()}")
                self.next()
                node = ast.Attr(name.line, name.col, node, name.value)
            elif tok.is_op("("):
                node = ast.Call(start.line, start.col, node, self.arguments(self.next(), "call"))
            elif tok.is_op("["):
                self.next()
                self._nest(tok)
                index = self.expression()
                self.expect_op("]", f"to close the '[' opened at {tok.line}:{tok.col}")
                self.depth -= 1
                node = ast.Index(tok.line, tok.col, node, index)
            else:
                return node

    def arguments(self, open_: Token, what: str) -> list[ast.Node]:
        """Comma-separated expressions up to ')' (the '(' is already consumed)."""
        self._nest(open_)
        args: list[ast.Node] = []
        if self.tok.is_op(")"):
            self.next()
            self.depth -= 1
            return args
        while True:
            if self.tok.is_op(")", ","):
                raise self.error(f"expected an argument, found {self.tok.describe()}")
            args.append(self.expression())
            if self.tok.is_op(","):
                self.next()
                continue
            if self.tok.is_op(")"):
                self.next()
                self.depth -= 1
                return args
            raise self.error(f"expected ')' to close the {what} opened at {open_.line}:{open_.col}, "
                             f"found {self.tok.describe()}")

    def primary(self) -> ast.Node:
        """A literal, a name, or a parenthesized expression."""
        tok = self.tok
        if tok.kind in ("num", "str"):
            self.next()
            return ast.Literal(tok.line, tok.col, tok.value)
        if tok.is_kw("true", "false"):
            self.next()
            return ast.Literal(tok.line, tok.col, tok.value == "true")
        if tok.kind == "id":
            self.next()
            return ast.Name(tok.line, tok.col, tok.value)
        if tok.is_op("("):
            self.next()
            self._nest(tok)
            self.skip_newlines()
            node = self.expression()
            self.expect_op(")", f"to close the '(' opened at {tok.line}:{tok.col}")
            self.depth -= 1
            return node
        raise self.error(f"expected an expression, found {tok.describe()}")
