"""The parser: the syntax tree of each construct, and syntax errors with exact positions."""
from __future__ import annotations

import pytest

from deployer.script import ScriptError, parse
from deployer.script import ast


def one(text: str) -> ast.Node:
    body = parse(text).body
    assert len(body) == 1, body
    return body[0]


def syntax_error(text: str, filename: str = "t.ops") -> ScriptError:
    with pytest.raises(ScriptError) as info:
        parse(text, filename)
    return info.value


def test_separators_newlines_semicolons_doubled_and_none():
    assert len(parse("a()\nb();c();;\n;;d()").body) == 4


def test_var_declarations():
    node = one("var double x = 1.0")
    assert isinstance(node, ast.VarDecl) and (node.type, node.name) == ("double", "x")
    assert one("var array a").init is None
    assert one("var array a(3)").args[0].value == 3
    assert one("const int N = 3").const


def test_constructor_with_a_space_before_the_parenthesis():
    node = one("var array a = array (1.0, 2.0)")
    assert isinstance(node.init, ast.Call) and len(node.init.args) == 2


def test_precedence_and_associativity():
    node = one("x = 1 + 2 * 3 - 4").value
    assert node.op == "-" and node.left.op == "+" and node.left.right.op == "*"
    node = one("x = a || b && c == d < e").value
    assert node.op == "||" and node.right.op == "&&" and node.right.right.op == "=="
    assert one("x = (1 + 2) * 3").value.left.op == "+"


def test_unary_minus_and_not():
    node = one("NOISE_MIN[wheel-1] = -noise_level")
    assert isinstance(node.target, ast.Index) and node.target.index.op == "-"
    assert isinstance(node.value, ast.Unary) and node.value.op == "-"
    assert one("x = !a").value.op == "!"


def test_calls_with_and_without_parentheses():
    assert isinstance(one("Comp.configure").expr, ast.Attr)
    call = one('Supervisor.AddBodyPart(1, "base", false, false, true)').expr
    assert isinstance(call, ast.Call) and ast.dotted(call.func) == "Supervisor.AddBodyPart"
    assert [a.value for a in call.args] == [1, "base", False, False, True]


def test_call_arguments_may_span_lines():
    assert len(one('connect("A.out",\n        "B.in",\n        ConnPolicy())').expr.args) == 3


def test_property_and_field_assignment():
    assert ast.dotted(one('Comp.svc.prop = "x"').target) == "Comp.svc.prop"
    assert one("cp.type = BUFFER").target.name == "type"


def test_if_then_else_forms():
    node = one("if x then a() else b()")
    assert isinstance(node, ast.If) and node.else_ is not None
    node = one("if (x) then {\n a()\n b()\n}\nelse {\n c()\n}")
    assert len(node.then.body) == 2 and len(node.else_.body) == 1
    node = one("if x then\n  a()")
    assert node.else_ is None
    assert isinstance(one("if (x) { a() }"), ast.If)


def test_if_without_else_gives_the_line_end_back():
    body = parse("if x then a()\nb()").body
    assert len(body) == 2 and body[0].else_ is None


def test_nested_if_else():
    node = one("if a then { if b then c() else d() } else { e() }")
    assert isinstance(node.then.body[0], ast.If) and node.then.body[0].else_ is not None


def test_loops_and_break():
    node = one("while i < 3 { i = i + 1; if i == 2 then break }")
    assert isinstance(node, ast.While) and len(node.body.body) == 2
    node = one("for (var int i = 0; i < 3; i = i + 1) { x() }")
    assert isinstance(node, ast.For) and isinstance(node.init, ast.VarDecl)
    assert one("for (;;) { break }").cond is None


def test_try_catch_and_ternary():
    assert isinstance(one("try a() catch b()"), ast.Try)
    assert isinstance(one("x = a ? 1 : 2").value, ast.Ternary)


def test_error_string_has_position_source_line_and_caret():
    err = syntax_error('var int a = 1\nconnect("A.out", "B.in", ConnPolicy();\n', "base.ops")
    assert str(err) == (
        "base.ops:2:38: expected ')' to close the call opened at 2:8, found ';'\n"
        '    connect("A.out", "B.in", ConnPolicy();\n'
        "                                         ^")
    assert (err.filename, err.line, err.column) == ("base.ops", 2, 38)
    assert err.source_line == 'connect("A.out", "B.in", ConnPolicy();'


def test_caret_keeps_tabs_so_it_lines_up():
    err = syntax_error("\tx = = 1")
    assert str(err).splitlines()[-1] == "    \t    ^"


@pytest.mark.parametrize("text, line, col, message", [
    ("x = (1 + 2", 1, 11, "expected ')' to close the '(' opened at 1:5, found end of file"),
    ("if x a()", 1, 6, "expected 'then' after the condition of the 'if' at 1:1, found name 'a'"),
    ("var dobule x", 1, 5, "unknown type 'dobule' (did you mean: double?)"),
    ("var int", 1, 8, "expected a variable name after 'var int', found end of line"),
    ("var 3 x", 1, 5, "expected a type after 'var'"),
    ("a() b()", 1, 5, "expected a new line or ';' after the statement, found name 'b'"),
    ("x = \n", 1, 5, "expected an expression, found end of file"),
    ("1 = 2", 1, 3, "cannot assign to this expression"),
    ("{ a()", 1, 6, "expected '}' to close the block opened at 1:1, found end of file"),
    ("a() }", 1, 5, "unexpected '}' without a matching '{'"),
    ("x[1 = 2", 1, 5, "expected ']' to close the '[' opened at 1:2, found '='"),
    ("Comp.", 1, 6, "expected a name after '.', found end of line"),
    ("f(1,)", 1, 5, "expected an argument, found ')'"),
    ("break", 1, 1, "'break' outside a loop"),
    ("if x then", 1, 10, "expected a statement or a '{' block, found end of file"),
    ("const int N", 1, 12, "expected '=' and a value for constant 'N'"),
    ("then", 1, 1, "expected a statement, found keyword 'then'"),
])
def test_syntax_errors_say_what_was_expected(text, line, col, message):
    err = syntax_error(text)
    assert (err.line, err.column) == (line, col), str(err)
    assert message in err.message, err.message


def test_deep_nesting_is_a_script_error_not_a_crash():
    for text in ("(" * 5000, "-" * 5000 + "1", "{" * 5000, "x = " + "a[" * 5000):
        err = syntax_error(text)
        assert "nesting deeper than" in err.message
