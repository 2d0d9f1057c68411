"""The interpreter: every construct the deployment scripts use, against a fake deployer."""
from __future__ import annotations

import numpy as np
import pytest

from deployer.core.lifecycle import State
from deployer.core.ports import ConnPolicy
from deployer.script import Interpreter, ScriptError

SERGIO_LIKE = """\
# the shape of SERGIO's base script, quirks included
import("rtt_ros")
ros.import("soem_beckhoff_drivers")
require("print")
loadService("HARDWARE", "os")
os.setenv("BASE_SLAVE", "Soem.Slave_1001")

var string BASE_SLAVE_1 = os.getenv("BASE_SLAVE")
var double Ts = 0.001
var double WHEELRAD = 0.075
var double GEOMFACTOR = 0.5
var double BITS2WHEELTORQUE = 2046.0/5.0
var double SCALE = 0.25*WHEELRAD/GEOMFACTOR
var double TWOPI = 2.0*3.141592
var array CONV = array (1.0/BITS2WHEELTORQUE, 1.0/BITS2WHEELTORQUE);;
var int wheel = 2
var double noise_level = 0.5
var array NOISE_MIN = array(4)
NOISE_MIN[wheel-1] = -noise_level
var strings PARTS = strings("base", "torso")
var ints SIZES = ints(1, 2)

loadComponent("Soem", "TEST::Bus")
Soem.ifname = "enp3s0"
Soem.configure
loadComponent("Conversion", "TEST::Gain")
setActivity("Conversion", 0.0, HighestPriority, ORO_SCHED_RT)
Conversion.vectorsize = 2
Conversion.gain = CONV
Conversion.configure()
var ConnPolicy cp = ConnPolicy()
cp.type = BUFFER; cp.size = 10
connect("Conversion.out", BASE_SLAVE_1 + ".analogOuts", ConnPolicy())
connect(BASE_SLAVE_1 + ".encoder1", "Conversion.in", cp)
stream("Conversion.out", ros.topic("/sergio/base/out"))
loadComponent("Supervisor", "TEST::Supervisor")
addPeer("Supervisor", "Conversion")
Supervisor.AddBodyPart(1, "base", false, false, true)
Soem.start()
if Soem.isRunning() then {
    print.ln("running at ", 1.0/Ts, " Hz")
} else {
    print.ln("not running")
}
waitForInterrupt()
"""


def test_a_sergio_like_script_runs_unchanged(run, deployer):
    interp = run(SERGIO_LIKE, "base.ops")
    v = interp.variables
    assert v["BASE_SLAVE_1"] == "Soem.Slave_1001"
    assert v["SCALE"] == pytest.approx(0.25 * 0.075 / 0.5)
    assert v["CONV"].tolist() == pytest.approx([5.0 / 2046.0] * 2)
    assert v["NOISE_MIN"].tolist() == [0.0, -0.5, 0.0, 0.0]
    assert v["PARTS"] == ["base", "torso"] and v["SIZES"] == [1, 2]
    soem, conv = deployer.peers["Soem"], deployer.peers["Conversion"]
    assert soem.ifname == "enp3s0" and soem.state == State.Running
    assert conv.state == State.Stopped and conv.gain.tolist() == pytest.approx([5.0 / 2046.0] * 2)
    assert soem.services["Slave_1001"].ports["encoder1"].connected()
    assert deployer.log[-1] == ("wait",)
    assert ("connect", "Soem.Slave_1001.encoder1", "Conversion.in",
            ConnPolicy(type=1, size=10)) in deployer.log
    assert deployer.streams == [("Conversion.out", ("topic", "/sergio/base/out"))]
    assert deployer.activities["Conversion"] == (0.0, 99, 1)
    assert deployer.peers["Supervisor"].parts == [(1, "base", False, False, True)]
    assert deployer.peers["Supervisor"].peers["Conversion"] is conv
    assert deployer.printed == ["running at 1000 Hz"]
    assert deployer.env == {"BASE_SLAVE": "Soem.Slave_1001"}


@pytest.mark.parametrize("decl, value", [
    ("var double x = 1", 1.0), ("var float x = 2", 2.0), ("var int x = 3", 3),
    ("var uint x = 3", 3), ("var bool x = true", True), ('var string x = "s"', "s"),
    ("var double x", 0.0), ("var int x", 0), ("var bool x", False), ("var string x", ""),
    ("var strings x", []), ("var ints x", []), ("var ConnPolicy x", ConnPolicy()),
    ("var array x(2)", [0.0, 0.0]), ("var array x(2, 1.5)", [1.5, 1.5]),
    ("var double x(2)", 2.0), ("const double x = 1.5", 1.5),
])
def test_declarations_and_defaults(interp, decl, value):
    interp.run_text(decl)
    got = interp.variables["x"]
    assert (got.tolist() if isinstance(got, np.ndarray) else got) == value
    assert type(interp.variables["x"]) is type(value) or isinstance(got, np.ndarray)


def test_empty_array_default(interp):
    interp.run_text("var array x")
    assert isinstance(interp.variables["x"], np.ndarray) and interp.variables["x"].size == 0


@pytest.mark.parametrize("expr, value", [
    ("1 + 2 * 3", 7), ("(1 + 2) * 3", 9), ("7 / 2", 3), ("-7 / 2", -3), ("7.0 / 2", 3.5),
    ("7 % 3", 1), ("2.0*3.141592", 6.283184), ("-2 - -3", 1), ("1 < 2 && 2 < 3", True),
    ("1 > 2 || !false", True), ("1 == 1.0", True), ('"a" + 1.5 + " " + 3', "a1.5 3"),
    ("true ? 1 : 2", 1), ("double(3) / 2", 1.5), ("int(7.9)", 7), ("3 != 3", False),
    ("2 <= 2", True), ("0.25*0.075/0.5", 0.0375),
])
def test_expressions(interp, expr, value):
    assert interp.eval_statement(expr) == pytest.approx(value) if isinstance(value, float) \
        else interp.eval_statement(expr) == value


def test_logic_short_circuits(interp):
    # the right side would fail (unknown name) if it were evaluated
    assert interp.eval_statement("false && nosuchthing") is False
    assert interp.eval_statement("true || nosuchthing") is True


def test_arrays_index_size_and_copy_semantics(run):
    interp = run("""
        var array a = array(1.0, 2.0, 3.0)
        var array b = a
        b[0] = 10
        var array c = array(a)
        var int n = a.size
        var int m = a.size()
        var double last = a[a.size - 1]
        var ints i = ints(4, 5)
        i[1] = 6
        var strings s = strings("x", "y")
        s[0] = "z"
    """)
    v = interp.variables
    assert v["a"].tolist() == [1.0, 2.0, 3.0] and v["b"].tolist() == [10.0, 2.0, 3.0]
    assert v["c"].tolist() == [1.0, 2.0, 3.0] and v["n"] == 3 and v["m"] == 3
    assert v["last"] == 3.0 and type(v["last"]) is float
    assert v["i"] == [4, 6] and v["s"] == ["z", "y"]


def test_variable_assignment_converts_to_the_declared_type(run):
    interp = run("var double x = 1\nx = 2\nvar int n = 1\nn = n + 1")
    assert interp.variables["x"] == 2.0 and type(interp.variables["x"]) is float
    assert interp.variables["n"] == 2


def test_property_assignment_and_read(run, deployer):
    interp = run("""
        loadComponent("G", "TEST::Gain")
        G.vectorsize = 3
        G.gain = array(3, 2.0)
        G.names = strings("a", "b")
        G.NJ = 4
        var int n = G.vectorsize
        var array g = G.gain
        g[0] = 5.0
    """)
    g = deployer.peers["G"]
    assert g.vectorsize == 3 and g.gain.tolist() == [2.0, 2.0, 2.0] and g.names == ["a", "b"]
    assert g.Nj == 4  # through the alias
    assert interp.variables["n"] == 3
    assert g.gain[0] == 2.0  # the variable is a copy


def test_property_element_assignment(run, deployer):
    run('loadComponent("G", "TEST::Gain")\nG.gain = array(1.0, 2.0)\nG.gain[1] = 7')
    assert deployer.peers["G"].gain.tolist() == [1.0, 7.0]


def test_service_property_and_operation(run, deployer):
    run('loadComponent("G", "TEST::Gain")\nloadService("G", "marshalling")\n'
        'G.marshalling.loadProperties("g.cpf")')
    assert ("load", "G", "g.cpf") in deployer.log
    svc = deployer.peers["G"].provides("svc")
    svc.add_property("threshold", "double", 1.0)
    run("G.svc.threshold = 2.5")
    assert deployer.peers["G"].threshold == 2.5


def test_calls_with_and_without_parentheses(run, deployer):
    run('loadComponent("A", "TEST::Gain")\nloadComponent("B", "TEST::Gain")\n'
        "A.configure\nB.configure()\nA.start\nB.start()")
    assert deployer.peers["A"].state == State.Running == deployer.peers["B"].state


def test_operations_return_values(run, interp):
    run('loadComponent("S", "TEST::Supervisor")')
    assert interp.eval_statement("S.getState") == "PreOperational"
    assert interp.eval_statement("S.getName()") == "S"
    assert interp.eval_statement("S.getName().size") == 1
    assert interp.eval_statement("S.isConfigured") is False


def test_port_methods(run, interp, deployer):
    run('loadComponent("A", "TEST::Gain")\nloadComponent("B", "TEST::Gain")\n'
        'connect("A.out", "B.in", ConnPolicy())')
    assert interp.eval_statement("A.out.connected()") is True
    assert interp.eval_statement("B.in.connected") is True
    interp.eval_statement("A.out.write(array(1.0, 2.0))")
    assert interp.eval_statement("B.in.read()").tolist() == [1.0, 2.0]
    interp.eval_statement("B.in.clear()")
    assert interp.eval_statement("B.in.read()") is None
    interp.eval_statement("A.out.disconnect()")
    assert not deployer.peers["B"].ports["in"].connected()


def test_nested_service_ports(run, interp):
    run('loadComponent("Soem", "TEST::Bus")\nSoem.configure()')
    assert interp.eval_statement("Soem.Slave_1001.encoder1.connected()") is False


def test_conn_policy_fields(run):
    interp = run("var ConnPolicy cp\ncp.type = CIRCULAR_BUFFER\ncp.size = 5\ncp.init = true\n"
                 "cp.lock_policy = LOCKED\nvar int t = cp.type")
    cp = interp.variables["cp"]
    assert (cp.type, cp.size, cp.init, cp.lock_policy) == (2, 5, True, 1)
    assert interp.variables["t"] == 2


def test_conn_policy_variable_passed_to_connect_is_a_copy(run, deployer):
    run('loadComponent("A", "TEST::Gain")\nloadComponent("B", "TEST::Gain")\n'
        'var ConnPolicy cp\ncp.type = BUFFER\nconnect("A.out", "B.in", cp)\ncp.size = 99')
    assert deployer.log[-1][3].size == 0


def test_if_else_and_nested_blocks(run, deployer):
    run("""
        require("print")
        var int x = 2
        if x == 1 then print.ln("one") else print.ln("not one")
        if (x > 1) then {
            if x > 5 then {
                print.ln("big")
            } else {
                print.ln("medium")
            }
        }
        else
        {
            print.ln("small")
        }
        if x == 2 then
            print.ln("two")
    """)
    assert deployer.printed == ["not one", "medium", "two"]


def test_while_for_break_and_try(run, deployer):
    interp = run("""
        var int i = 0
        var int total = 0
        while i < 10 { i = i + 1; if i == 5 then break; total = total + i }
        for (var int k = 0; k < 3; k = k + 1) { total = total + 100 }
        var bool caught = false
        try Supervisor.start() catch caught = true
        try { nosuchname() }
    """)
    assert interp.variables["total"] == 1 + 2 + 3 + 4 + 300
    assert interp.variables["caught"] is True


def test_constants_are_global_names(interp):
    assert interp.eval_statement("DATA") == 0
    assert interp.eval_statement("LOCK_FREE") == 2 and interp.eval_statement("UNSYNC") == 0
    assert interp.eval_statement("LowestPriority") == 0
    assert interp.eval_statement("ORO_SCHED_OTHER") == 0


def test_deployer_is_reachable_by_its_name(interp):
    assert interp.eval_statement("HARDWARE.getName()") == "HARDWARE"


def test_eval_statement_shares_the_top_level_scope(run, interp):
    run("var double gain = 2.5")
    assert interp.eval_statement("gain * 2") == 5.0
    assert interp.eval_statement("gain = 3") == 3.0
    assert interp.variables["gain"] == 3.0
    assert interp.eval_statement("var int k = 4") == 4


def test_fresh_scope_option(interp):
    interp.run_text("var int hidden = 1", "a.ops", fresh_scope=True)
    assert "hidden" not in interp.variables


def test_wait_for_interrupt_without_callback_is_a_no_op(deployer):
    Interpreter(deployer).run_text("waitForInterrupt()")


def test_variables_shadow_deployer_names(run, interp):
    run("var int connect = 3")
    assert interp.eval_statement("connect + 1") == 4


def test_run_file_reads_and_names_the_file(tmp_path, interp):
    path = tmp_path / "x.ops"
    path.write_text("var int a = 1\nb = 2\n")
    with pytest.raises(ScriptError) as info:
        interp.run_file(path)
    assert info.value.filename == str(path) and info.value.line == 2
    with pytest.raises(ScriptError, match="cannot read script"):
        interp.run_file(tmp_path / "missing.ops")
