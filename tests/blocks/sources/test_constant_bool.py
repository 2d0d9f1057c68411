"""SOURCES::ConstantBool."""
import pytest

from deployer.testing import Harness

from blocks.sources.constant_bool import ConstantBool
from deployer.core.errors import PropertyTypeError


def test_writes_the_boolean_every_period():
    h = Harness(ConstantBool, {"value": True}, period=0.001)
    h.step(3)
    assert h.outputs("out") == [True, True, True]
    h.comp.property("value").set(False)
    h.step()
    assert h.output("out") is False


def test_a_write_of_another_type_is_refused_and_the_value_kept():
    h = Harness(ConstantBool, {"value": True}, period=0.001)
    with pytest.raises(PropertyTypeError, match="value expects bool"):
        h.comp.property("value").set(1.0)
    h.step()
    assert h.output("out") is True
