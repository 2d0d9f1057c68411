"""SOURCES::ConstantBool."""
from deployer.testing import Harness

from blocks.sources.constant_bool import ConstantBool


def test_writes_the_boolean_every_period():
    h = Harness(ConstantBool, {"value": True}, period=0.001)
    h.step(3)
    assert h.outputs("out") == [True, True, True]
    h.comp.property("value").set(False)
    h.step()
    assert h.output("out") is False
