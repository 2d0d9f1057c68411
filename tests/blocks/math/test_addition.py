"""MATH::Addition: dynamic ports in1_ev, in2..inN, out; element-wise sum."""
import logging

import numpy as np
import pytest

from deployer.testing import Harness

from blocks.math.addition import Addition
from deployer.core import ConnPolicy, Engine, State, connect
from deployer.core.component import TaskContext
from deployer.core.errors import PropertyTypeError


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


def test_bad_samples_flow_to_the_output_instead_of_stopping_it(caplog):
    """Issue 14.1: a bad sample used to be skipped, Addition stopped writing and the
    Safety behind it never ran again. Now every trigger writes: NaN (or an unreadable
    sample, read as NaN) reaches out, and sizes follow the library's rule, said once."""
    h = Harness(Addition, {"vectorsize": 2, "numberofinputs": 2})
    h.run({"in2": np.array([1.0, 1.0]), "in1_ev": np.zeros(2)})
    h.run({"in2": np.array([1.0, np.nan]), "in1_ev": np.zeros(2)})
    out = h.output("out")
    assert out[0] == 1.0 and np.isnan(out[1])
    h.run({"in1_ev": np.array([np.inf, 0.0])})        # in2 still NaN in element 1
    assert h.output("out")[0] == np.inf and np.isnan(h.output("out")[1])
    h.run({"in2": np.array([2.0, 3.0]), "in1_ev": np.zeros(2)})
    np.testing.assert_array_equal(h.output("out"), [2.0, 3.0])  # no NaN kept anywhere
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for _ in range(3):
            h.run({"in2": np.array([5.0]), "in1_ev": np.array([1.0, 1.0, 7.0])})
        h.run({"in1_ev": "garbage"})
    np.testing.assert_array_equal(h.outputs("out")[-2], [6.0, 1.0])  # padded 0, extra ignored
    assert np.isnan(h.output("out")).all()
    assert len(h.outputs("out")) == 8                  # every trigger wrote
    messages = [r.getMessage() for r in caplog.records]
    assert sum("input in2 received 1 values where 2 are expected" in m for m in messages) == 1
    assert sum("input in1_ev received 3 values where 2 are expected" in m for m in messages) == 1
    assert sum("input in1_ev received string 'garbage'" in m for m in messages) == 1
    assert h.comp.state == State.Running


def test_ports_shape_cannot_change_while_running():
    h = Harness(Addition, {"vectorsize": 2, "numberofinputs": 2})
    for prop, value in (("numberofinputs", 3), ("vectorsize", 3)):
        with pytest.raises(PropertyTypeError, match=f"{prop} cannot change while uut runs"):
            h.comp.property(prop).set(value)
    assert h.comp.numberofinputs == 2 and h.comp.vectorsize == 2 and "in3" not in h.comp.ports
    h.run({"in2": np.array([1.0, 2.0]), "in1_ev": np.array([1.0, 1.0])})
    np.testing.assert_array_equal(h.output("out"), [2.0, 3.0])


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
