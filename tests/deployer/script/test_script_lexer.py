"""The lexer: tokens, positions, numbers, strings, comments and its errors."""
from __future__ import annotations

import pytest

from deployer.script import ScriptError
from deployer.script.errors import Source
from deployer.script.lexer import tokenize


def toks(text: str) -> list[tuple[str, object]]:
    return [(t.kind, t.value) for t in tokenize(Source("t.ops", text))]


def test_positions_are_one_based_lines_and_columns():
    tokens = tokenize(Source("t.ops", "var int x\n  x = 3"))
    assert [(t.value, t.line, t.col) for t in tokens if t.kind != "nl"][:6] == [
        ("var", 1, 1), ("int", 1, 5), ("x", 1, 9), ("x", 2, 3), ("=", 2, 5), (3, 2, 7)]


@pytest.mark.parametrize("text, value", [
    ("3", 3), ("1.0", 1.0), ("1e-3", 1e-3), (".5", 0.5), ("2.", 2.0), ("1.5e+3", 1500.0),
    ("0x1F", 31), ("1.0f", 1.0), ("3u", 3), ("3.141592", 3.141592)])
def test_numbers(text, value):
    (kind, v), *_ = toks(text)
    assert kind == "num" and v == value and type(v) is type(value)


def test_int_literals_stay_int_and_doubles_are_float():
    assert type(toks("2")[0][1]) is int
    assert type(toks("2.0")[0][1]) is float


def test_dot_after_a_name_is_member_access_not_a_number():
    assert toks("x.5") [:3] == [("id", "x"), ("op", "."), ("num", 5)]


def test_strings_and_escapes():
    assert toks(r'"a\n\t\"b\\"')[0] == ("str", 'a\n\t"b\\')
    assert toks('"Soem.Slave_1001.encoder1"')[0] == ("str", "Soem.Slave_1001.encoder1")


def test_comments_of_all_three_kinds():
    assert toks("a # b c\nd // e\n/* f\n g */ h") == [
        ("id", "a"), ("nl", None), ("id", "d"), ("nl", None), ("id", "h"), ("nl", None),
        ("eof", None)]


def test_newlines_inside_brackets_do_not_end_a_statement():
    assert toks("f(1,\n 2)\ng") == [
        ("id", "f"), ("op", "("), ("num", 1), ("op", ","), ("num", 2), ("op", ")"),
        ("nl", None), ("id", "g"), ("nl", None), ("eof", None)]


def test_two_character_operators():
    ops = [v for k, v in toks("a<=b==c!=d&&e||!f>=g") if k == "op"]
    assert ops == ["<=", "==", "!=", "&&", "||", "!", ">="]


def test_keywords_and_identifiers_with_digits_and_underscores():
    assert toks("if BASE_SLAVE_1 then")[:3] == [("kw", "if"), ("id", "BASE_SLAVE_1"), ("kw", "then")]


@pytest.mark.parametrize("text, line, col, message", [
    ('x = "abc', 1, 5, "unterminated string"),
    ("a\n  /* never closed", 2, 3, "unterminated comment"),
    ("x @ y", 1, 3, "unexpected character '@'"),
    ("x = 'a'", 1, 5, "strings are written in double quotes"),
    ("12abc", 1, 1, "invalid number '12a'"),
    (r'"a\q"', 1, 3, r"unknown escape sequence '\q'"),
    ("99999999999999999999999", 1, 1, "too large"),
])
def test_lexer_errors_have_positions(text, line, col, message):
    with pytest.raises(ScriptError) as info:
        tokenize(Source("t.ops", text))
    err = info.value
    assert (err.filename, err.line, err.column) == ("t.ops", line, col)
    assert message in err.message
