"""Ports and properties made at configure: the core reconciles them (a second configure
keeps what it declares again, with its connections and values, and removes the rest;
cleanup removes them all); the components only declare."""
from __future__ import annotations

import pytest

from deployer.core import ConnPolicy, Property, TaskContext, connect


class Dyn(TaskContext):
    """``n`` inputs of ``size`` and a property per input, made at configure."""
    n = Property("int", 2, "inputs")
    size = Property("int", 3, "their size")
    fail = Property("bool", False, "refuse the configure after making the ports")

    def configure_hook(self) -> bool:
        for i in range(1, self.n + 1):
            self.add_input(f"in{i}", "doubles", size=self.size)
            self.add_property(f"gain{i}", "double", 1.0, f"gain of in{i}")
        return not self.fail

    def add_flag(self) -> None:   # what an operation adds (Supervisor.AddBodyPart does)
        self.add_input("flag", "bool")


@pytest.fixture
def rig():
    src, c = TaskContext("src"), Dyn("c")
    outs = [src.add_output(f"o{i}", "doubles") for i in range(4)]
    assert c.configure()
    for i in (1, 2):
        connect(outs[i], c.port(f"in{i}"), ConnPolicy())
    return c, outs


def test_a_second_configure_keeps_what_it_declares_again_with_connections_and_values(rig):
    c, _ = rig
    ports = [c.port("in1"), c.port("in2")]
    c.gain1 = 5.0
    assert c.configure()
    assert [c.port("in1"), c.port("in2")] == ports and all(p.connected() for p in ports)
    assert c.gain1 == 5.0


def test_a_port_declared_otherwise_is_new_and_one_not_declared_is_removed(rig):
    c, _ = rig
    c.property("size").set(4)
    c.property("n").set(1)
    assert c.configure()
    assert not c.port("in1").connected() and c.port("in1").size == 4
    assert "in2" not in c.ports and "gain2" not in c.properties and not hasattr(c, "gain2")


def test_cleanup_removes_what_configure_made_but_not_what_an_operation_added(rig):
    c, outs = rig
    c.add_flag()
    assert c.cleanup()
    assert set(c.ports) == {"flag"} and not any(k.startswith("gain") for k in c.properties)
    assert not outs[1].channels                      # the connections went with the ports
    assert c.configure() and "flag" in c.ports       # the operation's port is never reconciled


def test_a_failed_configure_removes_nothing(rig):
    c, _ = rig
    c.property("fail").set(True)
    c.property("n").set(1)
    assert not c.configure()
    assert c.port("in2").connected()


def test_remove_property_drops_the_value_too():
    c = Dyn("c")
    c.add_property("extra", "double", 2.0)
    assert c.extra == 2.0
    c.remove_property("extra")
    assert "extra" not in c.properties and not hasattr(c, "extra")
