"""SOEM::ReadEncoders: unwrapping, SI conversion, velocity on the engine clock, resets."""
import logging

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from budget import examples

from blocks.soem.read_encoders import ReadEncoders
from deployer.core import DeployerError, State
from deployer.core.errors import PropertyTypeError
from deployer.core.msgs import EncoderMsg
from deployer.testing import Harness

RANGE = 65536
HALF = RANGE // 2


def make(enc2si=(0.001, 0.002), offset=None, **kw):
    props = {"encoderbits": RANGE, "enc2SI": list(enc2si)}
    if offset is not None:
        props["offset"] = list(offset)
    return Harness(ReadEncoders, props, **kw)


def feed(h, *raws):
    for i, raw in enumerate(raws):
        h.feed(f"enc{i + 1}_in", EncoderMsg(value=int(raw)))
    h.step()


# -- configuration ---------------------------------------------------------------------
def test_ports_are_made_at_configure_one_per_encoder():
    h = make(enc2si=(1.0, 1.0, 1.0))
    names = set(h.comp.ports)
    assert {"enc1_in", "enc2_in", "enc3_in", "out", "vel", "out_enc", "in_reNull", "in_init"} <= names
    assert "enc4_in" not in names
    assert h.comp.port("enc1_in").event and not h.comp.port("enc2_in").event
    assert h.comp.port("out").size == 3
    assert h.comp.type_name == "SOEM::ReadEncoders"


@pytest.mark.parametrize("props, words", [
    ({"enc2SI": []}, ["enc2SI", "0 entries"]),
    ({"enc2SI": [1.0] * 11}, ["enc2SI", "11 entries"]),
    ({"enc2SI": [1.0, 1.0], "offset": [0.0]}, ["offset has 1 entry, enc2SI has 2"]),
    ({"enc2SI": [1.0], "offset": [np.inf]}, ["offset[0] = inf is not a finite number"]),
    ({"enc2SI": [1.0], "encoderbits": 1}, ["encoderbits", "= 1 must be at least 2"]),
    ({"enc2SI": [float("nan")]}, ["enc2SI[0] = nan is not a finite number"]),
])
def test_bad_configuration_is_refused_naming_component_and_property(props, words):
    h = Harness(ReadEncoders, props, name="Encoders")
    assert not h.configured
    assert h.comp.state == State.PreOperational
    assert "Encoders" in h.comp.last_error
    for w in words:
        assert w in h.comp.last_error


def test_start_fails_when_an_encoder_input_is_not_connected():
    h = make(start=False)
    h.comp.port("enc2_in").disconnect()
    assert not h.comp.start()
    assert "enc2_in" in h.comp.last_error and "uut" in h.comp.last_error


def test_second_configure_keeps_connections_and_drops_extra_ports():
    h = make(enc2si=(1.0, 1.0, 1.0), start=False)
    h.comp.property("enc2SI").set([1.0, 1.0])
    assert h.comp.configure()
    assert "enc3_in" not in h.comp.ports
    assert h.comp.port("enc2_in").connected()
    assert h.comp.start()


# -- unwrapping --------------------------------------------------------------------------
def test_positions_start_at_zero_and_counts_at_the_first_raw_value():
    h = make()
    feed(h, 1000, 60000)
    np.testing.assert_array_equal(h.output("out"), [0.0, 0.0])
    np.testing.assert_array_equal(h.output("out_enc"), [1000, 60000])
    np.testing.assert_array_equal(h.output("vel"), [0.0, 0.0])


def test_wrap_forward_and_backward_counts_one_turn():
    h = make(enc2si=(1.0, 1.0))
    feed(h, 65530, 5)
    feed(h, 4, 65533)     # +10 through the top, -8 through zero
    np.testing.assert_array_equal(h.output("out_enc"), [65540, -3])
    np.testing.assert_array_equal(h.output("out"), [10.0, -8.0])


def test_a_jump_of_exactly_half_the_range_is_not_a_turn():
    h = make(enc2si=(1.0, 1.0))
    feed(h, 0, HALF)
    feed(h, HALF, 0)
    np.testing.assert_array_equal(h.output("out"), [HALF, -HALF])
    feed(h, HALF + HALF - 1, HALF + 1)   # +32767 and +32769: the second is a turn backwards
    np.testing.assert_array_equal(h.output("out"), [2 * HALF - 1, -HALF - (HALF - 1)])


steps = st.lists(st.integers(-(HALF - 1), HALF - 1), min_size=1, max_size=60)


@settings(max_examples=examples(60), deadline=None)
@given(start=st.tuples(st.integers(0, RANGE - 1), st.integers(0, RANGE - 1)),
       walk1=steps, walk2=steps)
def test_turns_are_counted_at_any_speed_below_half_a_range_per_sample(start, walk1, walk2):
    n = min(len(walk1), len(walk2))
    h = make(enc2si=(0.5, -2.0))
    pos = np.array(start, dtype=np.int64)
    feed(h, *pos)
    total = np.zeros(2, dtype=np.int64)
    for d in zip(walk1[:n], walk2[:n]):
        total += d
        feed(h, *((pos + total) % RANGE))
        np.testing.assert_array_equal(h.output("out_enc"), pos + total)
        np.testing.assert_allclose(h.output("out"), [0.5 * total[0], -2.0 * total[1]])


# -- SI, offset, resets -------------------------------------------------------------------
def test_offset_is_the_position_at_the_first_sample():
    h = make(enc2si=(0.01, 0.01), offset=(1.5, -0.25))
    feed(h, 100, 100)
    np.testing.assert_allclose(h.output("out"), [1.5, -0.25])
    feed(h, 200, 0)
    np.testing.assert_allclose(h.output("out"), [2.5, -1.25])


def test_in_init_sets_the_current_positions_and_motion_continues_from_there():
    h = make(enc2si=(0.001, 0.001), offset=(7.0, 7.0))
    feed(h, 10, 20)
    feed(h, 110, 20)
    h.feed("in_init", np.array([0.3, 0.4]))
    feed(h, 110, 20)
    np.testing.assert_allclose(h.output("out"), [0.3, 0.4])
    feed(h, 210, 10)
    np.testing.assert_allclose(h.output("out"), [0.4, 0.39])
    # counts are not touched by a reset
    np.testing.assert_array_equal(h.output("out_enc"), [210, 10])


def test_in_init_in_the_same_tick_as_the_first_sample_applies_to_it():
    h = make(enc2si=(0.001, 0.001))
    h.feed("in_init", np.array([0.3, 0.4]))
    feed(h, 500, 600)
    np.testing.assert_allclose(h.output("out"), [0.3, 0.4])


def test_reNull_makes_the_positions_read_offset_again():
    h = make(enc2si=(1.0, 1.0), offset=(2.0, 0.0))
    feed(h, 0, 0)
    feed(h, 50, 60)
    h.feed("in_reNull", True)
    feed(h, 50, 60)
    np.testing.assert_allclose(h.output("out"), [2.0, 0.0])
    h.feed("in_reNull", False)   # false does nothing
    feed(h, 51, 61)
    np.testing.assert_allclose(h.output("out"), [3.0, 1.0])


def test_ResetEncoders_operation_and_its_errors():
    h = make(enc2si=(0.001, 0.001))
    feed(h, 0, 0)
    feed(h, 1000, 2000)
    assert h.comp.operation("ResetEncoders")([0.0, 1.0]) is True
    feed(h, 1000, 2000)
    np.testing.assert_allclose(h.output("out"), [0.0, 1.0])
    with pytest.raises(DeployerError, match="uut.ResetEncoders expects 2 finite values"):
        h.comp.operation("ResetEncoders")([1.0])
    with pytest.raises(DeployerError, match="finite"):
        h.comp.operation("ResetEncoders")([1.0, float("nan")])


def test_ResetEncoders_before_the_first_sample_applies_at_it():
    h = make(enc2si=(0.001, 0.001))
    h.comp.operation("ResetEncoders")([0.25, 0.5])
    feed(h, 1234, 4321)
    np.testing.assert_allclose(h.output("out"), [0.25, 0.5])


def test_in_init_follows_the_size_rule_and_a_nan_one_is_ignored_with_one_message(caplog):
    h = make()
    feed(h, 0, 0)
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for _ in range(3):
            h.feed("in_init", np.array([1.0, np.nan]))
            feed(h, 0, 0)
        np.testing.assert_allclose(h.output("out"), [0.0, 0.0])   # the calibration stays
        h.feed("in_init", np.array([1.0, 2.0, 3.0]))                # the extra value is ignored
        feed(h, 0, 0)
        np.testing.assert_allclose(h.output("out"), [1.0, 2.0])
    messages = [r.getMessage() for r in caplog.records]
    assert sum("in_init delivered [1.0, nan]" in m and "ignored" in m for m in messages) == 1
    assert sum("input in_init received 3 values where 2 are expected" in m for m in messages) == 1


def test_a_sample_that_is_not_a_counter_reads_nan_and_the_unwrapping_resumes(caplog):
    """It used to be dropped: the outputs kept the last position, as if the wheel stood."""
    h = make(enc2si=(1.0, 1.0))
    feed(h, 65530, 100)
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.feed("enc1_in", EncoderMsg(value=5))
        h.feed("enc2_in", EncoderMsg(value=float("nan")))
        h.step()
        out, vel, counts = h.output("out"), h.output("vel"), h.output("out_enc")
        assert out[0] == 11.0 and np.isnan(out[1]) and np.isnan(vel[1]) and np.isnan(counts[1])
        h.feed("enc1_in", EncoderMsg(value=6))
        h.feed("enc2_in", EncoderMsg(value=None))
        h.step()
        assert np.isnan(h.output("out")[1])
    feed(h, 7, 103)                                   # valid again: +3 counts over 3 ms
    np.testing.assert_array_equal(h.output("out"), [13.0, 3.0])
    np.testing.assert_allclose(h.output("vel"), [1000.0, 1000.0])
    assert sum("enc2_in delivered" in r.getMessage() for r in caplog.records) == 1
    assert h.comp.state == State.Running


def test_an_encoder_whose_first_sample_is_bad_reads_nan_not_silence():
    h = make(enc2si=(1.0, 1.0))
    h.feed("enc1_in", EncoderMsg(value=10))
    h.feed("enc2_in", EncoderMsg(value="x"))
    h.step()
    out = h.output("out")
    assert out[0] == 0.0 and np.isnan(out[1])
    feed(h, 11, 500)                                  # its first valid sample reads offset
    np.testing.assert_array_equal(h.output("out"), [1.0, 0.0])


def test_out_of_range_raw_value_is_taken_modulo_and_logged_once(caplog):
    h = make(enc2si=(1.0, 1.0))
    feed(h, 10, 10)
    with caplog.at_level(logging.WARNING, logger="deployer"):
        feed(h, RANGE + 20, 10)
        feed(h, RANGE + 30, 10)
    np.testing.assert_array_equal(h.output("out"), [20.0, 0.0])
    assert sum("outside" in r.message for r in caplog.records) == 1
    assert h.comp.state == State.Running


# -- velocity ----------------------------------------------------------------------------
def test_velocity_is_the_difference_over_the_engine_time_between_samples():
    h = make(enc2si=(0.001, 0.002))
    feed(h, 0, 0)
    feed(h, 5, 65531)                 # 1 ms later: +5 and -5 counts
    np.testing.assert_allclose(h.output("vel"), [5.0, -10.0])
    h.step()                          # a missed sample: nothing triggers, nothing written
    feed(h, 15, 65521)                # 2 ms after the last sample: +10 / -10 counts
    np.testing.assert_allclose(h.output("vel"), [5.0, -10.0])


def test_velocity_of_a_periodic_reader_holds_over_a_missed_sample():
    h = make(enc2si=(0.001, 0.001), period=0.001)
    feed(h, 0, 0)
    feed(h, 3, 3)
    np.testing.assert_allclose(h.output("vel"), [3.0, 3.0])
    h.step()                          # runs without new data
    np.testing.assert_allclose(h.output("vel"), [3.0, 3.0])
    np.testing.assert_allclose(h.output("out"), [0.003, 0.003])
    feed(h, 9, 9)
    np.testing.assert_allclose(h.output("vel"), [3.0, 3.0])


def test_stop_start_keeps_the_position_and_restarts_the_velocity():
    h = make(enc2si=(1.0, 1.0))
    feed(h, 0, 0)
    feed(h, 10, 10)
    assert h.comp.stop() and h.comp.start()
    h.step(5)
    feed(h, 20, 20)
    np.testing.assert_allclose(h.output("out"), [20.0, 20.0])
    np.testing.assert_allclose(h.output("vel"), [0.0, 0.0])
    feed(h, 21, 21)
    np.testing.assert_allclose(h.output("vel"), [1000.0, 1000.0])


def test_nothing_is_written_until_every_encoder_reported():
    h = make()
    h.feed("enc1_in", EncoderMsg(value=5))
    h.step()
    assert h.output("out") is None
    feed(h, 6, 7)
    np.testing.assert_allclose(h.output("out"), [0.001, 0.0])


# -- run-time writes and exactness ----------------------------------------------------------
def test_bad_writes_while_running_are_refused_and_the_old_values_kept():
    h = make(enc2si=(0.001, 0.002), offset=(0.5, 0.5))
    feed(h, 100, 200)
    for prop, bad in (("enc2SI", [0.003, -0.5]), ("enc2SI", [1.0]), ("encoderbits", 4096)):
        with pytest.raises(PropertyTypeError, match=f"{prop} cannot change while uut runs"):
            h.comp.property(prop).set(bad)
    for bad, words in (([1.0], "offset has 1 entry, enc2SI has 2"),
                       ([np.nan, 0.0], "offset[0] = nan is not a finite number")):
        with pytest.raises(PropertyTypeError, match="refused while uut runs; it stays") as err:
            h.comp.property("offset").set(bad)
        assert words in str(err.value)
    feed(h, 110, 190)
    np.testing.assert_allclose(h.output("out"), [0.5 + 0.01, 0.5 - 0.02])
    h.comp.property("offset").set([0.0, 0.0])         # a good one is used at the next reNull
    h.feed("in_reNull", True)
    feed(h, 110, 190)
    np.testing.assert_allclose(h.output("out"), [0.0, 0.0])


def test_start_refuses_an_enc2SI_resized_since_configure():
    h = make(enc2si=(1.0, 1.0), start=False)
    h.comp.property("enc2SI").set([1.0, 1.0, 1.0])    # allowed while stopped ...
    assert not h.comp.start()                         # ... but the ports are those of configure
    assert "enc2SI changed since configure" in h.comp.last_error and "configure again" in h.comp.last_error
    assert h.comp.configure() and h.comp.start() is False        # now 3 inputs, one not connected


def test_a_counter_value_beyond_2_53_goes_through_a_float_as_any_other():
    h = Harness(ReadEncoders, {"encoderbits": 2 ** 60, "enc2SI": [1.0]})
    feed(h, 2 ** 53 + 1)  # float(2**53 + 1) rounds to 2**53
    np.testing.assert_array_equal(h.output("out_enc"), [2.0 ** 53])
