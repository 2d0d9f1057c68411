"""Bit-level conversions of the simulated boards, against hand and numpy computations."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from budget import examples

from blocks.sim.conversions import (adc_volts, adc_volts_array, calliper_reading, command_bits,
                                    encoder_count, thermistor_temperature, thermistor_volts,
                                    wrap_counter)

FAST = settings(max_examples=examples(60), deadline=None)


@pytest.mark.parametrize("value, clamp, bits", [
    (0.4, 2000, 0), (0.6, 2000, 1), (-0.6, 2000, -1), (1999.4, 2000, 1999), (2000.7, 2000, 2000),
    (3000.0, 2000, 2000), (-5000.0, 2000, -2000), (999.6, 1000, 1000), (-1000.2, 1000, -1000),
    (float("nan"), 2000, 0), (float("inf"), 2000, 0),
])
def test_command_bits_round_then_clamp(value, clamp, bits):
    assert command_bits(value, clamp) == bits


@FAST
@given(st.floats(-1e5, 1e5), st.integers(1, 4000))
def test_command_bits_is_the_clamped_nearest_integer(value, clamp):
    b = command_bits(value, clamp)
    assert isinstance(b, int) and -clamp <= b <= clamp
    assert b == int(np.clip(np.rint(value), -clamp, clamp))


def test_sixteen_bit_counter_wraps_both_ways():
    assert wrap_counter(65535) == 65535
    assert wrap_counter(65536) == 0
    assert wrap_counter(65537) == 1
    assert wrap_counter(-1) == 65535
    assert wrap_counter(-65536) == 0


@FAST
@given(st.integers(-10**9, 10**9))
def test_counter_is_the_count_modulo_two_to_the_sixteen(count):
    assert wrap_counter(count) == count % 65536


def test_encoder_counts_2000_per_revolution_and_floors():
    assert encoder_count(2 * math.pi, 2000) == 2000
    assert encoder_count(2 * math.pi * 0.4999 / 2000, 2000) == 0
    assert encoder_count(-1e-9, 2000) == -1
    assert encoder_count(1.0, 2000, sign=-1.0) == math.floor(-2000 / (2 * math.pi))


def test_calliper_resolution_is_a_hundredth_of_a_millimetre_and_wraps_at_0_65536_m():
    assert calliper_reading(0.3123456) == pytest.approx(0.31235, abs=1e-12)
    assert calliper_reading(0.3123449) == pytest.approx(0.31234, abs=1e-12)
    assert calliper_reading(0.65535) == pytest.approx(0.65535, abs=1e-12)
    assert calliper_reading(0.65536) == 0.0
    assert calliper_reading(0.6600012) == pytest.approx(0.6600012 - 0.65536, abs=1e-5)


@FAST
@given(st.floats(0.0, 2.0))
def test_calliper_reading_is_the_length_modulo_the_register(length):
    r = calliper_reading(length)
    assert 0.0 <= r < 0.65536
    assert round(r / 1e-5) == round(length / 1e-5) % 65536


def test_adc_is_twelve_bits_of_3_3_volts_and_saturates():
    assert adc_volts(3.3) == pytest.approx(3.3)
    assert adc_volts(5.0) == pytest.approx(3.3)
    assert adc_volts(-1.0) == 0.0
    assert adc_volts(1.0) == pytest.approx(round(1.0 / 3.3 * 4095) / 4095 * 3.3)
    lsb = 3.3 / 4095
    assert adc_volts(2 * lsb + 0.4 * lsb) == pytest.approx(2 * lsb)


@FAST
@given(st.lists(st.floats(-1.0, 4.0), min_size=1, max_size=8))
def test_adc_array_agrees_with_the_scalar_conversion(values):
    got = adc_volts_array(np.array(values))
    assert got.tolist() == pytest.approx([adc_volts(v) for v in values], abs=1e-12)


def test_thermistor_matches_the_base_script_numbers():
    assert thermistor_temperature(3.3) == pytest.approx(23.0, abs=0.2)  # "about 3.3 V reads 23 C"
    assert thermistor_volts(30.0) == pytest.approx(3.04, abs=0.01)      # the trip level
    assert thermistor_volts(22.0) > 3.3  # ambient saturates the ADC, so it reads ~22.85 C


@FAST
@given(st.floats(-20.0, 120.0))
def test_thermistor_volts_inverts_the_polynomial(temperature):
    v = thermistor_volts(temperature)
    assert v < 36.73 / (2 * 1.465)  # the falling branch
    assert thermistor_temperature(v) == pytest.approx(temperature, abs=1e-9)
