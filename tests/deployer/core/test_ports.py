"""Ports and connection policies: DATA, BUFFER, CIRCULAR_BUFFER, init, N:M, type checks."""
import numpy as np
import pytest

from deployer.core import ConnPolicy, ConnectionError_, NewData, NoData, OldData, TaskContext, connect
from deployer.core.msgs import EncoderMsg


def pair(in_type="doubles", out_type="doubles", in_size=None, out_size=None, event=False):
    a, b = TaskContext("a"), TaskContext("b")
    return a.add_output("out", out_type, size=out_size), b.add_input("in", in_type, event=event, size=in_size)


def test_data_keeps_latest_then_old_data():
    out, inp = pair()
    assert inp.read() == (NoData, None)
    connect(out, inp)
    out.write(1.0); out.write(2.0)
    assert inp.read() == (NewData, 2.0)
    assert inp.read() == (OldData, 2.0)


def test_buffer_is_fifo_and_drops_newest_when_full():
    out, inp = pair()
    connect(out, inp, ConnPolicy(type=ConnPolicy.BUFFER, size=2))
    for v in (1, 2, 3):
        out.write(v)
    assert [inp.read() for _ in range(3)] == [(NewData, 1), (NewData, 2), (OldData, 2)]


def test_circular_buffer_drops_oldest():
    out, inp = pair()
    connect(out, inp, ConnPolicy(type=ConnPolicy.CIRCULAR_BUFFER, size=2))
    for v in (1, 2, 3):
        out.write(v)
    assert [inp.read()[1] for _ in range(2)] == [2, 3]


def test_init_policy_delivers_last_written_value():
    out, inp = pair()
    out.write(7.0)
    connect(out, inp, ConnPolicy(init=True))
    assert inp.read() == (NewData, 7.0)
    out2, inp2 = pair()
    out2.write(7.0)
    connect(out2, inp2)
    assert inp2.read() == (NoData, None)


def test_n_to_m():
    a, b = TaskContext("a"), TaskContext("b")
    o1, o2 = a.add_output("o1", "double"), a.add_output("o2", "double")
    i1, i2 = b.add_input("i1", "double"), b.add_input("i2", "double")
    for o in (o1, o2):
        for i in (i1, i2):
            connect(o, i)
    o1.write(1.0)
    assert i1.read() == (NewData, 1.0) and i2.read() == (NewData, 1.0)
    o2.write(2.0)
    assert i1.read() == (NewData, 2.0)


def test_either_order_and_direction_check():
    out, inp = pair()
    connect(inp, out)
    out.write(1.0)
    assert inp.read()[0] == NewData
    with pytest.raises(ConnectionError_, match="one must be an output"):
        connect(out, out)


def test_type_mismatch_is_refused_at_connect():
    out, inp = pair(in_type="EncoderMsg")
    with pytest.raises(ConnectionError_, match=r"a.out \(doubles\) to b.in \(soem_beckhoff_drivers/EncoderMsg\)"):
        connect(out, inp)


@pytest.mark.parametrize("out_size, in_size, rule", [
    (3, 4, "the missing elements read as 0"),     # SERGIO: jointErrors (3) -> a 4-channel filter
    (4, 3, "the extra elements are ignored"),     # and its 4 elements -> a Safety with Nj = 3
])
def test_vector_sizes_are_data_a_mismatch_connects_with_one_warning(caplog, out_size, in_size, rule):
    out, inp = pair(in_size=in_size, out_size=out_size)
    with caplog.at_level("WARNING", logger="deployer"):
        connect(out, inp)
    assert inp.connected()
    [record] = [r for r in caplog.records if "sizes differ" in r.getMessage()]
    text = record.getMessage()
    assert f"a.out ({out_size} elements) to b.in ({in_size} elements)" in text
    assert "RTT checks only the type" in text and rule in text


def test_size_from_property():
    a = TaskContext("a")
    a.add_property("vector_size", "int", 3)
    out = a.add_output("out", "doubles", size="vector_size")
    assert out.size == 3
    a.vector_size = 5
    assert out.size == 5


def test_event_port_triggers_owner():
    out, inp = pair(event=True)
    connect(out, inp)
    assert not inp.owner._triggered
    out.write(np.zeros(1))
    assert inp.owner._triggered


def test_full_buffer_does_not_trigger():
    out, inp = pair(event=True)
    connect(out, inp, ConnPolicy(type=ConnPolicy.BUFFER, size=1))
    out.write(1.0)
    inp.owner._triggered = False
    out.write(2.0)
    assert not inp.owner._triggered


def test_disconnect():
    out, inp = pair()
    connect(out, inp)
    inp.disconnect()
    assert not out.connected() and not inp.connected()


def test_message_types_connect():
    out, inp = pair("EncoderMsg", "EncoderMsg")
    connect(out, inp)
    out.write(EncoderMsg(5))
    assert inp.read()[1].value == 5
