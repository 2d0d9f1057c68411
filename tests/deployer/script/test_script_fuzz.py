"""Fuzzing: arbitrary text and mutated scripts raise nothing but ScriptError, and never hang."""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from budget import examples

from deployer.script import ScriptError, parse

VALID = """\
import("rtt_ros")
require("print")
loadService("HARDWARE", "os")
os.setenv("X", "1")
var double Ts = 0.001
var array a = array (1.0, 2.0/Ts);;
var int i = 0
var ints n = ints(1, 2)
var strings s = strings("a", "b")
a[i+1] = -Ts
loadComponent("G", "TEST::Gain")
loadComponent("Soem", "TEST::Bus")
Soem.configure
G.vectorsize = 2; G.gain = a
G.configure()
var ConnPolicy cp
cp.type = BUFFER; cp.size = 10
connect("Soem.Slave_1001.encoder1", "G.in", cp)
setActivity("G", 0.0, HighestPriority, ORO_SCHED_RT)
while i < 3 { i = i + 1 }
if (i == 3) then { print.ln("i=" + i) } else print.ln("no")
/* block */ # line
G.out.disconnect()
waitForInterrupt()
"""

TOKENS = ["var", "int", "double", "array", "if", "then", "else", "while", "for", "{", "}",
          "(", ")", "[", "]", ";", ",", ".", "=", "==", "+", "-", "*", "/", "%", "!", "&&",
          "||", "?", ":", "\n", "1", "1.5", ".5", "1e-3", '"s"', '"', "x", "G", "a", "true",
          "break", "try", "catch", "/*", "*/", "#", "//", "\\", "'", "G.gain", "G.in",
          "Soem.Slave_1001", "array(", "ConnPolicy()", "print.ln(", "const", "-1"]

text_or_tokens = st.one_of(
    st.text(max_size=200),
    st.lists(st.sampled_from(TOKENS), max_size=60).map(" ".join),
    st.lists(st.sampled_from(TOKENS), max_size=60).map("".join),
)


@st.composite
def mutated(draw) -> str:
    """VALID with a few random deletions, insertions, duplications and swaps."""
    text = VALID
    for _ in range(draw(st.integers(1, 6))):
        n = len(text)
        i = draw(st.integers(0, n))
        j = draw(st.integers(i, min(n, i + 40)))
        kind = draw(st.sampled_from(["delete", "insert", "token", "duplicate", "swap"]))
        if kind == "delete":
            text = text[:i] + text[j:]
        elif kind == "insert":
            text = text[:i] + draw(st.text(max_size=8)) + text[i:]
        elif kind == "token":
            text = text[:i] + draw(st.sampled_from(TOKENS)) + text[i:]
        elif kind == "duplicate":
            text = text[:i] + text[i:j] + text[i:]
        else:
            k = draw(st.integers(0, n))
            text = text[:i] + text[k:k + 1] + text[i + 1:]
    return text


FUZZ = settings(max_examples=examples(150), deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


def _only_script_errors(fn, text: str) -> None:
    try:
        fn(text)
    except ScriptError as err:
        assert err.line >= 1 and err.column >= 1
        str(err)  # formatting never fails either


@FUZZ
@given(text_or_tokens)
def test_parser_raises_only_script_errors(text):
    _only_script_errors(parse, text)


@FUZZ
@given(text_or_tokens)
def test_interpreter_raises_only_script_errors_on_arbitrary_text(make_interp, text):
    _only_script_errors(make_interp().run_text, text)


@FUZZ
@given(mutated())
def test_mutated_scripts_raise_only_script_errors(make_interp, text):
    _only_script_errors(make_interp().run_text, text)


def test_the_unmutated_script_runs(make_interp):
    make_interp().run_text(VALID)
