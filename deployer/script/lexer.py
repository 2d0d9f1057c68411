"""The lexer: script text to tokens, each with its 1-based line and column."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .errors import Source

KEYWORDS = frozenset({"var", "const", "if", "then", "else", "while", "for", "break",
                      "try", "catch", "true", "false"})

# longest first, so "<=" wins over "<"
OPERATORS = ("==", "!=", "<=", ">=", "&&", "||", "+", "-", "*", "/", "%", "<", ">",
             "!", "=", "(", ")", "[", "]", "{", "}", ",", ";", ".", "?", ":")

ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "0": "\0", "a": "\a", "b": "\b",
           "f": "\f", "v": "\v", "\\": "\\", '"': '"', "'": "'"}


@dataclass(frozen=True)
class Token:
    """One token: ``kind`` is num, str, id, kw, op, nl (end of line) or eof."""
    kind: str
    value: Any
    line: int
    col: int

    def describe(self) -> str:
        """How error messages name this token ("';'", "name 'x'", "end of line")."""
        if self.kind == "nl":
            return "end of line"
        if self.kind == "eof":
            return "end of file"
        if self.kind == "id":
            return f"name '{self.value}'"
        if self.kind == "kw":
            return f"keyword '{self.value}'"
        if self.kind == "num":
            return f"number {self.value!r}"
        if self.kind == "str":
            text = self.value if len(self.value) <= 20 else self.value[:17] + "..."
            return f'string "{text}"'
        return f"'{self.value}'"

    def is_op(self, *ops: str) -> bool:
        """True when this is one of the operator/punctuation tokens ``ops``."""
        return self.kind == "op" and self.value in ops

    def is_kw(self, *words: str) -> bool:
        """True when this is one of the keywords ``words``."""
        return self.kind == "kw" and self.value in words


def _is_ident_start(c: str) -> bool:
    return c == "_" or ("a" <= c <= "z") or ("A" <= c <= "Z")


def _is_ident_char(c: str) -> bool:
    return _is_ident_start(c) or c.isdigit() and c.isascii()


def _is_digit(c: str) -> bool:
    return "0" <= c <= "9"


class Lexer:
    """Turns one script into a token list; raises ScriptError on a bad character."""

    def __init__(self, source: Source) -> None:
        self.src = source
        self.text = source.text
        self.pos = 0
        self.line = 1
        self.col = 1
        self.depth = 0  # ( and [ nesting: newlines inside them do not end a statement
        self.tokens: list[Token] = []

    def tokenize(self) -> list[Token]:
        """All tokens, ending with one ``eof`` token."""
        text, n = self.text, len(self.text)
        end = (1, 1)
        while self.pos < n:
            c = text[self.pos]
            if c == "\n":
                end = (self.line, self.col)
                self._newline(*end)
                self._advance(1)
            elif c in " \t\r\f\v":
                self._advance(1)
            elif c == "#" or text.startswith("//", self.pos):
                while self.pos < n and text[self.pos] != "\n":
                    self._advance(1)
            elif text.startswith("/*", self.pos):
                self._block_comment()
            elif _is_digit(c) or (c == "." and self.pos + 1 < n and _is_digit(text[self.pos + 1])
                                  and not self._after_value()):
                self._number()
            elif _is_ident_start(c):
                start, line, col = self.pos, self.line, self.col
                while self.pos < n and _is_ident_char(text[self.pos]):
                    self._advance(1)
                word = text[start:self.pos]
                self.tokens.append(Token("kw" if word in KEYWORDS else "id", word, line, col))
            elif c == '"':
                self._string()
            else:
                self._operator(c)
        # place the end of file at the end of the last line, where a caret can show it
        end_pos = end if text.endswith("\n") else (self.line, self.col)
        self._newline(*end_pos)
        self.tokens.append(Token("eof", None, *end_pos))
        return self.tokens

    # -- helpers -----------------------------------------------------------------------
    def _advance(self, count: int) -> None:
        for _ in range(count):
            if self.text[self.pos] == "\n":
                self.line += 1
                self.col = 1
            else:
                self.col += 1
            self.pos += 1

    def _newline(self, line: int, col: int) -> None:
        # one nl token per run of line ends, none inside brackets
        if self.depth == 0 and self.tokens and self.tokens[-1].kind != "nl":
            self.tokens.append(Token("nl", None, line, col))

    def _after_value(self) -> bool:
        # ".5" is a number, but in "x.5" or "f().5" the dot is member access
        last = self.tokens[-1] if self.tokens else None
        return last is not None and (last.kind in ("id", "num", "str") or last.is_op(")", "]"))

    def _block_comment(self) -> None:
        line, col = self.line, self.col
        end = self.text.find("*/", self.pos + 2)
        if end < 0:
            raise self.src.error("unterminated comment: '/*' without a closing '*/'", line, col)
        had_newline = "\n" in self.text[self.pos:end]
        self._advance(end + 2 - self.pos)
        if had_newline:
            self._newline(line, col)

    def _number(self) -> None:
        text, n = self.text, len(self.text)
        start, line, col = self.pos, self.line, self.col
        i = self.pos
        is_float = False
        if text.startswith(("0x", "0X"), i) and i + 2 < n and text[i + 2] in "0123456789abcdefABCDEF":
            i += 2
            while i < n and text[i] in "0123456789abcdefABCDEF":
                i += 1
            if i - start > 18:
                raise self.src.error(f"integer literal {text[start:start + 20]}... is too large",
                                     line, col)
            value: Any = int(text[start + 2:i], 16)
        else:
            while i < n and _is_digit(text[i]):
                i += 1
            if i < n and text[i] == "." and not (i + 1 < n and _is_ident_start(text[i + 1])
                                                 and text[i + 1] not in "eEf"):
                is_float = True
                i += 1
                while i < n and _is_digit(text[i]):
                    i += 1
            if i < n and text[i] in "eE":
                j = i + 1
                if j < n and text[j] in "+-":
                    j += 1
                if j < n and _is_digit(text[j]):
                    is_float = True
                    i = j
                    while i < n and _is_digit(text[i]):
                        i += 1
            literal = text[start:i]
            if not is_float and len(literal.lstrip("0")) > 19:
                raise self.src.error(f"integer literal {literal[:20]}... is too large", line, col)
            value = float(literal) if is_float else int(literal)
        # RTT's suffixes: 1.0f is a float (a double here), 3u an unsigned int
        if i < n and text[i] in "fF" and is_float:
            i += 1
        elif i < n and text[i] in "uU" and not is_float:
            i += 1
        if i < n and _is_ident_char(text[i]):
            raise self.src.error(f"invalid number '{text[start:i + 1]}': a number cannot be "
                                 "followed by a letter", line, col)
        self._advance(i - start)
        self.tokens.append(Token("num", value, line, col))

    def _string(self) -> None:
        text, n = self.text, len(self.text)
        line, col = self.line, self.col
        i = self.pos + 1
        out: list[str] = []
        while True:
            if i >= n or text[i] == "\n":
                raise self.src.error('unterminated string: expected a closing \'"\' on the same line',
                                     line, col)
            c = text[i]
            if c == '"':
                break
            if c == "\\":
                esc = text[i + 1] if i + 1 < n else ""
                if esc not in ESCAPES:
                    shown = esc if esc.isprintable() and esc else repr(esc)
                    raise self.src.error(f"unknown escape sequence '\\{shown}' in string "
                                         "(write '\\\\' for a backslash)", line, col + (i - self.pos))
                out.append(ESCAPES[esc])
                i += 2
            else:
                out.append(c)
                i += 1
        self._advance(i + 1 - self.pos)
        self.tokens.append(Token("str", "".join(out), line, col))

    def _operator(self, c: str) -> None:
        for op in OPERATORS:
            if self.text.startswith(op, self.pos):
                if op in "([":
                    self.depth += 1
                elif op in ")]":
                    self.depth = max(self.depth - 1, 0)
                elif op in "{}":
                    self.depth = 0  # a brace inside brackets is an error the parser reports
                self.tokens.append(Token("op", op, self.line, self.col))
                self._advance(len(op))
                return
        if c == "'":
            raise self.src.error("unexpected character \"'\": strings are written in double "
                                 "quotes", self.line, self.col)
        shown = c if c.isprintable() else repr(c)
        raise self.src.error(f"unexpected character '{shown}'", self.line, self.col)


def tokenize(source: Source) -> list[Token]:
    """Tokenize ``source``; raise ScriptError at the first character that fits no token."""
    return Lexer(source).tokenize()
