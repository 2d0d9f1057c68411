"""The parser: tokens to a syntax tree, by recursive descent, with messages saying what was expected."""
from __future__ import annotations

from deployer.core.errors import suggest

from . import ast
from .errors import Source
from .expressions import ExpressionParser
from .lexer import Token
from .values import TYPE_NAMES


class Parser(ExpressionParser):
    """Parses one script's statements; every syntax error is a ScriptError at the offending token."""

    def __init__(self, source: Source) -> None:
        super().__init__(source)
        self.loops = 0  # enclosing loops, for 'break'

    # -- statements --------------------------------------------------------------------
    def program(self) -> ast.Program:
        """The whole script."""
        body = self.statements(end=None)
        return ast.Program(1, 1, self.src.filename, body)

    def statements(self, end: Token | None) -> list[ast.Node]:
        """Statements up to '}' (when ``end`` is the opening brace) or end of file."""
        body: list[ast.Node] = []
        while True:
            while self.tok.kind == "nl" or self.tok.is_op(";"):
                self.next()
            if self.tok.kind == "eof":
                if end is not None:
                    raise self.error(f"expected '}}' to close the block opened at "
                                     f"{end.line}:{end.col}, found end of file")
                return body
            if self.tok.is_op("}"):
                if end is None:
                    raise self.error("unexpected '}' without a matching '{'")
                return body
            body.append(self.statement())
            tok = self.tok
            if not (tok.kind in ("nl", "eof") or tok.is_op(";", "}")):
                raise self.error(f"expected a new line or ';' after the statement, found {tok.describe()}")

    def statement(self) -> ast.Node:
        """One statement."""
        tok = self.tok
        if tok.is_kw("var", "const"):
            return self.var_decl()
        if tok.is_kw("if"):
            return self.if_stmt()
        if tok.is_kw("while"):
            return self.while_stmt()
        if tok.is_kw("for"):
            return self.for_stmt()
        if tok.is_kw("try"):
            return self.try_stmt()
        if tok.is_kw("break"):
            if not self.loops:
                raise self.error("'break' outside a loop")
            self.next()
            return ast.Break(tok.line, tok.col)
        if tok.is_op("{"):
            return self.block()
        if tok.kind == "kw" and tok.value not in ("true", "false"):
            raise self.error(f"expected a statement, found {tok.describe()}")
        return self.simple_statement()

    def simple_statement(self) -> ast.Node:
        """An expression statement or an assignment ``target = value``."""
        tok = self.tok
        expr = self.expression()
        if self.tok.is_op("="):
            eq = self.next()
            if not isinstance(expr, (ast.Name, ast.Attr, ast.Index)):
                raise self.error("cannot assign to this expression: expected a variable, "
                                 "a property, an element x[i] or a field x.f before '='", eq)
            self.skip_newlines()
            return ast.Assign(tok.line, tok.col, expr, self.expression())
        return ast.ExprStmt(tok.line, tok.col, expr)

    def block(self) -> ast.Block:
        """``{ statements }``."""
        open_ = self.expect_op("{")
        self._nest(open_)
        body = self.statements(end=open_)
        self.expect_op("}")
        self.depth -= 1
        return ast.Block(open_.line, open_.col, body)

    def body(self) -> ast.Node:
        """The statement controlled by if/else/while/for/try, on this line or the next."""
        self.skip_newlines()
        tok = self.tok
        if tok.kind == "eof" or tok.is_op("}", ";"):
            raise self.error(f"expected a statement or a '{{' block, found {tok.describe()}")
        self._nest(tok)
        node = self.statement()
        self.depth -= 1
        return node

    def var_decl(self) -> ast.VarDecl:
        """``var TYPE NAME [= expr | (args)]``."""
        kw = self.next()
        type_tok = self.tok
        if type_tok.kind != "id":
            raise self.error(f"expected a type after '{kw.value}' (one of {', '.join(TYPE_NAMES)}), "
                             f"found {type_tok.describe()}")
        if type_tok.value not in TYPE_NAMES:
            raise self.error(f"unknown type '{type_tok.value}'{suggest(type_tok.value, TYPE_NAMES)}; "
                             f"types are {', '.join(TYPE_NAMES)}")
        self.next()
        name_tok = self.tok
        if name_tok.kind != "id":
            raise self.error(f"expected a variable name after '{kw.value} {type_tok.value}', "
                             f"found {name_tok.describe()}")
        self.next()
        node = ast.VarDecl(kw.line, kw.col, type_tok.value, name_tok.value, const=kw.value == "const")
        if self.tok.is_op("="):
            self.next()
            self.skip_newlines()
            node.init = self.expression()
        elif self.tok.is_op("("):
            node.args = self.arguments(self.next(), "declaration")
        elif node.const:
            raise self.error(f"expected '=' and a value for constant '{node.name}', "
                             f"found {self.tok.describe()}")
        return node

    def if_stmt(self) -> ast.If:
        """``if COND then STMT [else STMT]`` ('then' may be left out before a block)."""
        kw = self.next()
        self.skip_newlines()
        cond = self.expression()
        self.skip_newlines()
        if self.tok.is_kw("then"):
            self.next()
        elif not self.tok.is_op("{"):
            raise self.error(f"expected 'then' after the condition of the 'if' at "
                             f"{kw.line}:{kw.col}, found {self.tok.describe()}")
        node = ast.If(kw.line, kw.col, cond, self.body())
        # 'else' may follow on a later line: look past line ends, give them back if absent
        save = self.i
        self.skip_newlines()
        if self.tok.is_kw("else"):
            self.next()
            node.else_ = self.body()
        else:
            self.i = save
        return node

    def while_stmt(self) -> ast.While:
        """``while COND STMT``."""
        kw = self.next()
        self.skip_newlines()
        cond = self.expression()
        self.loops += 1
        body = self.body()
        self.loops -= 1
        return ast.While(kw.line, kw.col, cond, body)

    def for_stmt(self) -> ast.For:
        """``for (init; cond; step) STMT``."""
        kw = self.next()
        open_ = self.expect_op("(", "after 'for'")
        parts: list[ast.Node | None] = []
        for closer in (";", ";", ")"):
            if self.tok.is_op(closer):
                parts.append(None)
            elif len(parts) == 1:
                parts.append(self.expression())
            else:
                parts.append(self.var_decl() if self.tok.is_kw("var") and not parts else self.simple_statement())
            self.expect_op(closer, f"in the 'for' opened at {open_.line}:{open_.col}")
        self.loops += 1
        body = self.body()
        self.loops -= 1
        return ast.For(kw.line, kw.col, parts[0], parts[1], parts[2], body)

    def try_stmt(self) -> ast.Try:
        """``try STMT [catch STMT]``."""
        kw = self.next()
        node = ast.Try(kw.line, kw.col, self.body())
        save = self.i
        self.skip_newlines()
        if self.tok.is_kw("catch"):
            self.next()
            node.handler = self.body()
        else:
            self.i = save
        return node


def parse(text: str, filename: str = "<string>") -> ast.Program:
    """Parse a whole script; raise ScriptError at the first syntax error."""
    parser = Parser(Source(filename, text))
    try:
        return parser.program()
    except RecursionError:  # MAX_DEPTH should prevent it; never let it escape raw
        raise parser.error("expression nested too deeply") from None
