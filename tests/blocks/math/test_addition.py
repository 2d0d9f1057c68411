"""MATH::Addition: dynamic ports in1_ev, in2..inN, out; element-wise sum."""
import numpy as np

from deployer.testing import Harness

from blocks.math.addition import Addition
from deployer.core import ConnPolicy, Engine, connect
from deployer.core.component import TaskContext


def test_ports_exist_only_after_configure():
    comp = Addition("add")
    assert "in1_ev" not in comp.ports and "out" not in comp.ports
    comp.vectorsize, comp.numberofinputs = 2, 3
    assert comp.configure()
    assert {"in1_ev", "in2", "in3", "out"} <= set(comp.ports)
    assert comp.ports["in1_ev"].event and not comp.ports["in2"].event
    assert "in4" not in comp.ports


def test_sum_triggered_by_in1_ev_with_missing_inputs_as_zero():
    h = Harness(Addition, {"vectorsize": 2, "numberofinputs": 3})
    assert h.started
    h.feed("in2", np.array([10.0, 20.0]))
    h.step()
    assert h.output("out") is None  # in2 alone does not trigger
    h.feed("in1_ev", np.array([1.0, 2.0]))
    h.step()
    np.testing.assert_array_equal(h.output("out"), [11.0, 22.0])  # in3 never written: zero
    h.feed("in3", np.array([100.0, 200.0]))
    h.feed("in1_ev", np.array([0.5, 0.5]))
    h.step()
    np.testing.assert_array_equal(h.output("out"), [110.5, 220.5])  # in2 held


def test_bad_secondary_sample_keeps_its_last_good_value():
    h = Harness(Addition, {"vectorsize": 2, "numberofinputs": 2})
    h.run({"in2": np.array([1.0, 1.0]), "in1_ev": np.zeros(2)})
    h.run({"in2": np.array([1.0, np.nan]), "in1_ev": np.zeros(2)})
    np.testing.assert_array_equal(h.output("out"), [1.0, 1.0])


def test_numberofinputs_must_be_1_to_10():
    for n in (0, 11):
        h = Harness(Addition, {"vectorsize": 1, "numberofinputs": n})
        assert not h.configured
        assert "numberofinputs" in h.comp.last_error and str(n) in h.comp.last_error
    assert Harness(Addition, {"vectorsize": 1, "numberofinputs": 10}).started


def test_reconfigure_keeps_connections_and_cleanup_removes_ports():
    eng = Engine()
    src = eng.add(TaskContext("src"))
    out = src.add_output("o", "doubles", size=2)
    add = eng.add(Addition("add"))
    add.vectorsize, add.numberofinputs = 2, 3
    assert add.configure()
    port = add.ports["in2"]
    connect(out, port, ConnPolicy())
    assert add.configure()  # from Stopped, without cleanup
    assert add.ports["in2"] is port and port.connected()
    add.numberofinputs = 2
    assert add.configure()
    assert "in3" not in add.ports and add.ports["in2"].connected()
    assert add.cleanup()
    assert not any(name.startswith("in") or name == "out" for name in add.ports)
    assert not out.connected()
    add.numberofinputs = 4
    assert add.configure()
    assert {"in1_ev", "in2", "in3", "in4", "out"} <= set(add.ports)
    assert len([p for p in add.ports if p.startswith("in")]) == 4
