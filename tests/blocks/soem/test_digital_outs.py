"""SOEM::DigitalOuts: nothing for a second after start, then the latched lines."""
import pytest

from blocks.soem.digital_outs import DigitalOuts
from deployer.core.errors import PropertyTypeError
from deployer.core.msgs import DigitalMsg
from deployer.testing import Harness


def lines(h):
    msg = h.output("digital_out")
    assert isinstance(msg, DigitalMsg)
    return msg.values


def test_ports_made_at_configure():
    h = Harness(DigitalOuts, {"number_of_bits": 3})
    assert {"in1", "in2", "in3", "digital_out"} <= set(h.comp.ports)
    assert "in4" not in h.comp.ports and h.comp.port("in1").event


def test_default_is_two_bits():
    h = Harness(DigitalOuts)
    assert {"in1", "in2"} <= set(h.comp.ports) and "in3" not in h.comp.ports


@pytest.mark.parametrize("n", [0, 9, -1])
def test_number_of_bits_outside_1_to_8_is_refused(n):
    h = Harness(DigitalOuts, {"number_of_bits": n}, name="Brakes")
    assert not h.configured
    assert "Brakes" in h.comp.last_error and "number_of_bits" in h.comp.last_error
    assert f"= {n} must be at {'least 1' if n < 1 else 'most 8'}" in h.comp.last_error


def test_number_of_bits_cannot_change_while_running():
    h = Harness(DigitalOuts, {"number_of_bits": 2})
    with pytest.raises(PropertyTypeError, match="number_of_bits cannot change while uut runs"):
        h.comp.property("number_of_bits").set(3)
    assert h.comp.number_of_bits == 2 and "in3" not in h.comp.ports


def test_nothing_is_written_during_the_first_second_then_the_latched_bits():
    h = Harness(DigitalOuts, {"number_of_bits": 3}, period=0.001)
    h.feed("in2", True)
    h.step(999)                      # t = 0 .. 0.998 s
    assert h.outputs("digital_out") == []
    h.step()                         # t = 0.999 s
    assert h.outputs("digital_out") == []
    h.step()                         # t = 1.000 s
    assert lines(h) == [False, True, False]
    h.feed("in1", True)
    h.feed("in2", False)
    h.step()
    assert lines(h) == [True, False, False]
    h.step()
    assert lines(h) == [True, False, False]   # latched without new data


def test_event_driven_it_wakes_up_after_the_second_by_itself():
    h = Harness(DigitalOuts, {"number_of_bits": 2})
    h.feed("in1", True)             # written once, early, as a brake release would be
    h.step(1200)
    assert [m.values for m in h.outputs("digital_out")] == [[True, False]]
    assert h.comp.time() >= 1.0


def test_the_second_counts_from_each_start_on_the_engine_clock():
    h = Harness(DigitalOuts, {"number_of_bits": 1}, period=0.001)
    h.step(1500)
    assert len(h.outputs("digital_out")) > 0
    h.comp.stop()
    h.comp.start()
    n = len(h.outputs("digital_out"))
    h.step(999)
    assert len(h.outputs("digital_out")) == n
    h.step(2)
    assert len(h.outputs("digital_out")) > n
