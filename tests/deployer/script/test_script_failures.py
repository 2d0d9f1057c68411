"""Runtime errors: positions, carets, suggestions, wrapped runtime errors, failed statements."""
from __future__ import annotations

import pytest

from deployer.core.errors import DeployerError
from deployer.script import ScriptError

SETUP = ('loadComponent("Soem", "TEST::Bus")\nloadComponent("G", "TEST::Gain")\n'
         'loadComponent("Sup", "TEST::Supervisor")\n')


def test_script_error_is_a_deployer_error():
    assert issubclass(ScriptError, DeployerError)


def test_unknown_port_with_suggestion_and_caret(fails):
    err = fails(SETUP + "Soem.configure()\nSoem.Slave_1001.encodr1.disconnect()", "soem.ops")
    assert str(err) == (
        "soem.ops:5:17: Soem.Slave_1001 has no port 'encodr1' (did you mean: encoder1?)\n"
        "    Soem.Slave_1001.encodr1.disconnect()\n"
        "                    ^")


def test_unknown_name_suggests_the_operation(fails):
    err = fails('loadComponnet("G", "TEST::Gain")')
    assert err.message == "unknown name 'loadComponnet' (did you mean: loadComponent?)"
    assert (err.line, err.column) == (1, 1)


def test_unknown_member_before_configure_hints_at_configure(fails):
    err = fails(SETUP + "Soem.Slave_1001.encoder1.disconnect()")
    assert "Soem has no port, property, operation, service or peer 'Slave_1001'" in err.message
    assert "only exist after Soem.configure()" in err.message


def test_unknown_property_in_assignment_suggests_properties_only(fails):
    err = fails(SETUP + "G.gian = array(1.0)")
    assert err.message == "G has no property 'gian' (did you mean: gain?)"
    assert (err.line, err.column) == (4, 3)


def test_unknown_service_hints_how_to_load_it(fails):
    assert 'require("print")' in fails('print.ln("x")').message


def test_assigning_to_a_port_is_refused(fails):
    assert "it is the output port G.out, not a property" in fails(SETUP + "G.out = 1").message


def test_property_type_error_is_wrapped_at_the_statement(fails):
    err = fails(SETUP + '\n  G.vectorsize = "three"')
    assert err.message == "property G.vectorsize expects int, got string 'three'"
    assert (err.line, err.column) == (5, 3)


def test_variable_type_errors(fails):
    assert fails("var int x = 1.5").message == "variable 'x' expects int, got double 1.5"
    assert fails('var double y = 1\ny = "a"').message == "variable 'y' expects double, got string 'a'"


def test_unknown_and_constant_variables(fails):
    err = fails("var int count = 1\ncuont = 2")
    assert err.message.startswith("unknown variable 'cuont' (did you mean: count?)")
    assert "cannot assign to constant 'N'" in fails("const int N = 1\nN = 2").message
    assert "it is a constant" in fails("BUFFER = 3").message


def test_operation_arity_error_is_wrapped(fails):
    err = fails(SETUP + "Sup.AddBodyPart(1)")
    assert "operation Sup.AddBodyPart takes 5 arguments, got 1" in err.message
    assert (err.line, err.column) == (4, 1)


def test_python_exception_from_a_call_is_wrapped(fails):
    err = fails(SETUP + "Sup.Crash()")
    assert err.message == "Sup.Crash raised KeyError: 'missing'"
    assert isinstance(err.__cause__, KeyError)


def test_connection_error_is_wrapped(fails):
    err = fails(SETUP + 'connect("G.out", "G.out", ConnPolicy())')
    assert "one must be an output port and the other an input port" in err.message


def test_failed_statement_stops_the_script_with_the_reason(fails, deployer):
    err = fails(SETUP + "G.vectorsize = 2\nG.configure()\nG.start()")
    assert str(err).splitlines()[0] == (
        "t.ops:5:1: G.configure() failed: gain has 1 entries, vectorsize is 2")
    assert not deployer.peers["G"].ports["out"].connected()


def test_failed_call_without_parentheses(fails):
    err = fails(SETUP + "G.vectorsize = 2\nG.configure")
    assert err.message == "G.configure() failed: gain has 1 entries, vectorsize is 2"


def test_failed_deployer_verb_uses_the_deployer_last_error(fails):
    err = fails('loadComponent("X", "NOPE::Thing")')
    assert err.message == "loadComponent(...) failed: unknown component type 'NOPE::Thing'"


def test_failed_operation_with_own_reason(fails):
    assert fails(SETUP + "Sup.Refuse()").message == "Sup.Refuse() failed: no body parts"


def test_false_inside_expressions_and_conditions_is_not_a_failure(run, interp):
    run(SETUP + "var bool ok = G.start()\nif !G.start() then { ok = true }")
    assert interp.variables["ok"] is True


def test_false_result_of_the_last_console_statement_is_a_value(run, interp):
    run(SETUP)
    assert interp.eval_statement("G.start()") is False
    with pytest.raises(ScriptError, match="G.start\\(\\) failed"):
        interp.eval_statement("G.start(); G.getName()")


@pytest.mark.parametrize("text, line, col, message", [
    ("var array a = array(3)\nvar double x = a[3]", 2, 18, "index 3 out of range: a has 3 elements"),
    ("var array a = array(3)\na[1.0] = 2", 2, 3, "an index must be an int, got double 1.0"),
    ("var int i = 1\ni[0] = 2", 2, 2, "cannot be indexed"),
    ('var double x = 1 - "a"', 1, 18, "operator '-' cannot combine int and string"),
    ("var int x = 1 / 0", 1, 15, "integer division by zero"),
    ("if 1 then x = 2", 1, 4, "the condition of 'if' must be a bool, got int 1"),
    ("var bool b = 1 && true", 1, 14, "the left side of '&&' must be a bool"),
    ("var array a = array(1.0)\na.sz", 2, 3, "has no method 'sz' (did you mean: size?)"),
    ("var ConnPolicy cp\ncp.tpye = BUFFER", 2, 4, "ConnPolicy has no field 'tpye' (did you mean: type?)"),
    ('var ConnPolicy cp\ncp.size = "x"', 2, 1, "field cp.size expects int, got string 'x'"),
    ("ConnPolicy(1)", 1, 1, "ConnPolicy() takes no arguments"),
    ("var int i = 0\ni()", 2, 1, "i is int 0, not an operation"),
    ("array(1.0, \"x\")", 1, 1, "array(...) expects doubles, a size, or a size and a double; got string 'x'"),
    ("var int i = 9223372036854775807\ni = i + 1", 2, 7, "integer overflow"),
])
def test_runtime_errors_are_located(fails, text, line, col, message):
    err = fails(text)
    assert (err.line, err.column) == (line, col), str(err)
    assert message in err.message, err.message


def test_port_method_errors(fails):
    assert "port G.in (input) has no method 'write'" in fails(SETUP + "G.in.write(1)").message
    assert "port G.out (output) has no method 'read'" in fails(SETUP + "G.out.read()").message
    assert "takes 1 arguments, got 0" in fails(SETUP + "G.out.write()").message


def test_endless_loop_is_stopped(interp):
    interp.max_iterations = 1000
    with pytest.raises(ScriptError, match="loop ran more than 1000 iterations"):
        interp.run_text("var int i = 0\nwhile true { i = i + 1 }")
    assert interp.variables["i"] == 1000


def test_a_flat_sum_is_not_nesting_however_long(interp):
    interp.run_text("var int x = " + "1+" * 5000 + "1")
    assert interp.variables["x"] == 5001


def test_deep_nesting_is_a_script_error(interp):
    with pytest.raises(ScriptError, match="nesting deeper than 60 levels"):
        interp.run_text("var int x = " + "(" * 500 + "1" + ")" * 500)


def test_nested_loops_share_one_step_budget(interp):
    """Three nested loops of 1 000 would run 10^9 steps: the cap per loop does not stop it,
    the global budget does, and no try statement catches that."""
    interp.max_steps = 200_000
    text = """var int n = 0
    try {
      for (var int i = 0; i < 1000; i = i + 1) {
        for (var int j = 0; j < 1000; j = j + 1) {
          for (var int k = 0; k < 1000; k = k + 1) { n = n + 1 }
        }
      }
    }"""
    with pytest.raises(ScriptError, match="more than 200,000 statements and loop iterations in all"):
        interp.run_text(text)
    assert interp.variables["n"] < 200_000


def test_error_stops_at_the_first_failing_statement(fails, deployer):
    fails(SETUP + "G.foo = 1\nloadComponent(\"After\", \"TEST::Gain\")")
    assert "After" not in deployer.peers


def test_errors_pickle_with_their_position():
    import pickle
    err = ScriptError("boom", "a.ops", 3, 4, "x = 1")
    err.included_from.append(("main.ops", 1, 1))
    copy = pickle.loads(pickle.dumps(err))
    assert str(copy) == str(err)
