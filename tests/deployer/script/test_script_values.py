"""Values: constructors, operators (C++ integer semantics), formatting and conversions."""
from __future__ import annotations

import math

import numpy as np
import pytest

from deployer.core.errors import DeployerError, PropertyTypeError
from deployer.core.ports import ConnPolicy
from deployer.script import values


def test_array_constructors_follow_rtt():
    assert values.make_array().tolist() == []
    assert values.make_array(3).tolist() == [0.0, 0.0, 0.0]
    assert values.make_array(3, 1.5).tolist() == [1.5, 1.5, 1.5]
    assert values.make_array(1.0, 2.0).tolist() == [1.0, 2.0]
    assert values.make_array(1.0).tolist() == [1.0]
    assert values.make_array(1, 2, 3).tolist() == [1.0, 2.0, 3.0]
    other = np.array([4.0, 5.0])
    copy = values.make_array(other)
    assert copy.tolist() == [4.0, 5.0] and copy is not other
    with pytest.raises(PropertyTypeError):
        values.make_array("x")
    with pytest.raises(DeployerError):
        values.make_array(-1)


def test_ints_and_strings_constructors():
    assert values.make_ints(1, 2) == [1, 2]
    assert values.make_ints([4, 5]) == [4, 5]
    assert values.make_strings("a", "b") == ["a", "b"]
    assert values.make_strings(2) == ["", ""]
    assert values.make_strings(2, "x") == ["x", "x"]
    with pytest.raises(PropertyTypeError):
        values.make_ints(1.5, 2)
    with pytest.raises(PropertyTypeError):
        values.make_strings("a", 1)


# the interface page's rule, with the real scripts' uses: values first (no conversion),
# then (size), then (size, value)
@pytest.mark.parametrize("text, expected", [
    ("ints(3)", [3]),                       # refinport_sizes = ints (3): one port of size 3
    ("ints (3)", [3]),
    ("ints(2)", [2]),                       # orders = ints(2): one polynomial of order 2
    ("ints(1)", [1]),                       # smaller = ints(1): "smaller than", not empty
    ("ints(1, 1, 1, 1)", [1, 1, 1, 1]),
    ("ints(2, 5)", [2, 5]),
    ("ints()", []),
    ("array(1.0)", [1.0]),                  # input_sizes = array(1.0)
    ("array(3)", [0.0, 0.0, 0.0]),          # 3 is an int, not a double: the size
    ("array(3, 2.0)", [2.0, 2.0, 2.0]),
    ("array(3.0, 3.0, 4.0)", [3.0, 3.0, 4.0]),
    ("strings(2)", ["", ""]),
    ('strings("WeakIntegrator")', ["WeakIntegrator"]),
])
def test_sequence_constructors_try_values_then_size_then_size_and_value(text, expected):
    from deployer.deployment import Deployer
    from deployer.script.interpreter import Interpreter
    got = Interpreter(Deployer()).eval_statement(text)
    assert list(np.asarray(got).tolist()) == expected
    assert type(got) is (np.ndarray if text.startswith("array") else list)


def test_conn_policy_constructor_and_constants():
    assert values.make_policy() == ConnPolicy()
    with pytest.raises(DeployerError):
        values.make_policy(1)
    assert values.CONSTANTS["BUFFER"] == 1 and values.CONSTANTS["CIRCULAR_BUFFER"] == 2
    assert values.CONSTANTS["HighestPriority"] == 99 and values.CONSTANTS["ORO_SCHED_RT"] == 1


@pytest.mark.parametrize("op, a, b, result", [
    ("+", 1, 2, 3), ("/", 7, 2, 3), ("/", -7, 2, -3), ("/", 7, -2, -3), ("%", -7, 3, -1),
    ("%", 7, -3, 1), ("*", 2, 3.0, 6.0), ("/", 1.0, 4, 0.25), ("-", 1, 0.5, 0.5),
    ("<", 1, 2.0, True), (">=", 2, 2, True), ("==", 1, 1.0, True), ("!=", "a", "b", True),
    ("<", "a", "b", True), ("==", True, False, False),
])
def test_binary_operators(op, a, b, result):
    out = values.binary(op, a, b)
    assert out == result and type(out) is type(result)


def test_string_concatenation_formats_numbers_like_iostream():
    assert values.binary("+", "Soem.Slave_1001", ".analogOuts") == "Soem.Slave_1001.analogOuts"
    assert values.binary("+", "x=", 1.5) == "x=1.5"
    assert values.binary("+", "x=", 3) == "x=3"
    assert values.binary("+", 3.0, " s") == "3 s"
    assert values.binary("+", "b=", True) == "b=true"
    assert values.to_string(1e-7) == "1e-07"
    assert values.to_string(1234567.0) == "1.23457e+06"
    assert values.to_string(np.array([1.0, 0.5])) == "[1, 0.5]"


def test_division_by_zero():
    with pytest.raises(DeployerError, match="integer division by zero"):
        values.binary("/", 1, 0)
    assert values.binary("/", 1.0, 0.0) == math.inf
    assert values.binary("/", -1, 0.0) == -math.inf
    assert math.isnan(values.binary("/", 0.0, 0.0))


def test_type_errors_name_both_sides():
    with pytest.raises(PropertyTypeError, match="operator '-' cannot combine string and int"):
        values.binary("-", "a", 1)
    with pytest.raises(PropertyTypeError, match="cannot compare string with int"):
        values.binary("==", "a", 1)
    with pytest.raises(PropertyTypeError, match="operator '\\*' cannot combine bool and int"):
        values.binary("*", True, 1)


def test_unary_and_overflow():
    assert values.unary("-", 3) == -3 and values.unary("!", False) is True
    with pytest.raises(PropertyTypeError):
        values.unary("-", "x")
    with pytest.raises(PropertyTypeError):
        values.unary("!", 1)
    with pytest.raises(DeployerError, match="overflow"):
        values.binary("*", 2 ** 62, 4)


def test_conversions_copy_and_check():
    a = np.array([1.0])
    b = values.convert("array", a, "variable 'b'")
    b[0] = 2.0
    assert a[0] == 1.0
    assert values.convert("float", 1, "x") == 1.0
    with pytest.raises(PropertyTypeError, match="variable 'x' expects int, got double 1.5"):
        values.convert("int", 1.5, "variable 'x'")
    with pytest.raises(PropertyTypeError, match="expects ConnPolicy"):
        values.convert("ConnPolicy", 1, "cp")
    assert values.to_int(-2.7) == -2 and values.to_double(2) == 2.0


def test_defaults():
    assert values.default("double") == 0.0 and values.default("string") == ""
    assert values.default("array").size == 0 and values.default("ints") == []
    assert values.default("ConnPolicy") == ConnPolicy()
