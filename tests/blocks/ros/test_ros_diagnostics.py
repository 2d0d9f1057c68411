"""ROS::RosDiagnostics: named vectors and flags as one DiagnosticStatus."""
import numpy as np
import pytest

from blocks.ros.ros_diagnostics import ERROR, OK, STALE, RosDiagnostics
from deployer.core import State
from deployer.core.errors import PropertyTypeError
from deployer.core.msgs import DiagnosticArray
from deployer.testing import Harness

PROPS = {"statusname": "torso", "NumberOfVectorPorts": 2, "NumberOfBoolPorts": 1}
NAMES = {"vecname1": "position", "vecname2": "error", "boolname1": "enabled"}


def make() -> Harness:
    return Harness(RosDiagnostics, PROPS, post=NAMES, period=0.1, tick=0.1)


def test_ports_and_properties_made_at_configure():
    h = make()
    for name in ("vec1", "vec2", "bool1", "diagnostics"):
        assert name in h.comp.ports
    assert h.comp.property("vecname2").get() == "error"


def test_reports_every_input_by_name():
    h = make()
    h.feed("vec1", np.array([0.3, 0.4]))
    h.feed("vec2", np.array([1e-4]))
    h.feed("bool1", True)
    h.step()
    d = h.output("diagnostics")
    assert isinstance(d, DiagnosticArray) and len(d.status) == 1
    s = d.status[0]
    assert s.name == "torso" and s.level == OK
    assert [(kv.key, kv.value) for kv in s.values] == [
        ("position", "0.3 0.4"), ("error", "0.0001"), ("enabled", "true")]


def test_missing_data_is_stale():
    h = make()
    h.feed("vec1", np.array([1.0]))
    h.step()
    s = h.output("diagnostics").status[0]
    assert s.level == STALE and "error" in s.message and "enabled" in s.message
    assert s.values[2].value == "no data"


def test_publishes_every_period_with_or_without_new_data():
    h = make()
    h.step(5)
    assert len(h.outputs("diagnostics")) == 5


def test_cleanup_removes_the_dynamic_interface():
    h = make()
    h.comp.stop()
    assert h.comp.cleanup()
    assert not any(n.startswith(("vec", "bool")) for n in h.comp.ports)
    assert "vecname1" not in h.comp.properties


def test_negative_count_refuses_configure():
    h = Harness(RosDiagnostics, {"NumberOfBoolPorts": -1})
    assert not h.configured and h.comp.state == State.PreOperational
    assert h.comp.last_error == "uut: property NumberOfBoolPorts = -1 must be at least 0"


def test_the_counts_cannot_change_while_running():
    h = make()
    with pytest.raises(PropertyTypeError, match="NumberOfVectorPorts cannot change while uut runs"):
        h.comp.property("NumberOfVectorPorts").set(3)
    assert h.comp.NumberOfVectorPorts == 2 and "vec3" not in h.comp.ports


def test_nan_is_shown_and_an_unreadable_vector_is_an_error(caplog):
    h = make()
    h.feed("vec1", np.array([np.nan, np.inf]))
    h.feed("vec2", "junk")
    h.feed("bool1", True)
    h.step()
    s = h.output("diagnostics").status[0]
    assert [kv.value for kv in s.values] == ["nan inf", "unreadable str", "true"]
    assert s.level == ERROR and s.message == "unreadable data from error"
    assert any(r.getMessage().startswith("uut: input vec2 received a str, not a vector of doubles")
               for r in caplog.records)
