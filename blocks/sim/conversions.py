"""Bit-level conversions of the simulated I/O boards: counters, DACs, ADCs, callipers.

Pure functions, so the quantisation the controllers see can be checked on its own.
"""
from __future__ import annotations

import math

import numpy as np

#: Thermistor polynomial of SERGIO's base script, T = c0 + c1 V + c2 V^2 [degC from V]
#: (tue-interfaces.md, "SOEM").
THERMISTOR_POLY = (128.1, -36.73, 1.465)


def command_bits(value: float, clamp: int) -> int:
    """An analog/PWM command as the board receives it: rounded to the nearest bit, then
    clamped to +-``clamp``; a non-finite value (bad data) gives 0."""
    if not math.isfinite(value):
        return 0
    bits = int(round(value))  # conditionals below: this runs per channel and cycle
    return -clamp if bits < -clamp else clamp if bits > clamp else bits


def encoder_count(angle: float, counts_per_rev: float, sign: float = 1.0) -> int:
    """The absolute incremental count of an encoder at ``angle`` [rad]: a quadrature
    counter steps once per count edge, so it floors (after a 1e-9 count nudge, so that
    whole revolutions computed in floating point land on their edge)."""
    return math.floor(sign * angle * counts_per_rev / (2.0 * math.pi) + 1e-9)


def wrap_counter(count: int, bits: int = 16) -> int:
    """A counter as a ``bits``-wide unsigned register shows it (0..2^bits-1, wrapping)."""
    return count & ((1 << bits) - 1)


def calliper_reading(length: float, resolution: float = 1e-5, bits: int = 16) -> float:
    """A digital calliper's reading [m]: ``length`` rounded to ``resolution`` (0.01 mm),
    carried in a ``bits``-wide register, so it wraps at 2^bits * resolution (0.65536 m)."""
    if not math.isfinite(length):
        return 0.0
    raw = int(round(length / resolution)) & ((1 << bits) - 1)
    return raw * resolution


def adc_volts(volts: float, full_scale: float = 3.3, bits: int = 12) -> float:
    """What a unipolar ``bits`` ADC reports for ``volts``: raw = round(V/FS*(2^bits-1)),
    saturating at 0 and full scale, given back as raw/(2^bits-1)*FS (the board's volts)."""
    top = (1 << bits) - 1
    if not math.isfinite(volts):
        return 0.0
    raw = int(round(volts * (top / full_scale)))
    raw = 0 if raw < 0 else top if raw > top else raw
    return raw / top * full_scale


def adc_volts_array(volts: np.ndarray, full_scale: float = 3.3, bits: int = 12) -> np.ndarray:
    """``adc_volts`` element-wise (non-finite inputs read 0)."""
    top = (1 << bits) - 1
    v = np.where(np.isfinite(volts), volts, 0.0)
    return np.clip(np.rint(v * (top / full_scale)), 0, top) * (full_scale / top)


def thermistor_temperature(volts: float, poly: tuple[float, float, float] = THERMISTOR_POLY) -> float:
    """The base script's conversion: T = c0 + c1 V + c2 V^2 [degC]."""
    c0, c1, c2 = poly
    return c0 + c1 * volts + c2 * volts * volts


def thermistor_volts(temperature: float, poly: tuple[float, float, float] = THERMISTOR_POLY) -> float:
    """The thermistor voltage that the base script reads as ``temperature`` [degC]: the
    root of c2 V^2 + c1 V + (c0 - T) = 0 on the falling branch (V below the vertex
    -c1/(2 c2) ~= 12.5 V, where the polynomial is monotonic). Temperatures beyond the
    vertex give the vertex voltage."""
    c0, c1, c2 = poly
    disc = c1 * c1 - 4.0 * c2 * (c0 - temperature)
    if disc <= 0.0:
        return -c1 / (2.0 * c2)
    return (-c1 - math.sqrt(disc)) / (2.0 * c2)
