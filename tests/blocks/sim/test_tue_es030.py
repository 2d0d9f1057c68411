"""The simulated TUeES030 board, through the SOEM master: counters, drives, ADCs, callipers."""
from __future__ import annotations

import math

import numpy as np
import pytest

from deployer.core.msgs import AnalogMsg, DigitalMsg

from blocks.sim.conversions import adc_volts, thermistor_temperature, thermistor_volts
from simbus_testkit import (PWM_VOLTS_PER_BIT, bus_dict, counts, rig, scripted, torque_of_bits)

DT = 0.001


@pytest.mark.parametrize("velocity", [2000.0, -2000.0])
def test_encoder_counter_wraps_at_sixteen_bits_in_both_directions(tmp_path, velocity):
    h = rig(tmp_path, bus_dict(base=scripted(velocity=[velocity, 0.0])))
    h.step(250)  # 637 counts a cycle: more than two wraps
    got = [m.value for m in h.outputs("Slave_1001.encoder1")]
    want = [counts(velocity * k * DT) % 65536 for k in range(250)]
    assert got == want
    assert all(0 <= v <= 65535 for v in got)
    jumps = np.diff(got)
    assert np.sum(np.abs(jumps) > 32768) >= 2  # it wrapped, at least twice
    unwrapped = (jumps + 32768) % 65536 - 32768  # what SOEM::ReadEncoders undoes
    assert int(np.sum(unwrapped)) == counts(velocity * 249 * DT)


def test_counter_starts_at_zero_whatever_the_shaft_angle(tmp_path):
    d = bus_dict(base=scripted(velocity=[0.0, 0.0], initial_angles=[1.234, -5.0]))
    d["slaves"]["Slave_1001"]["encoders"] = ["wheel1", {"target": "wheel2", "initial": 40000, "sign": -1.0}]
    h = rig(tmp_path, d)
    h.step(2)
    assert h.output("Slave_1001.encoder1").value == 0
    assert h.output("Slave_1001.encoder2").value == 40000
    assert h.output("Slave_1001.encoder3").value == 0  # not wired


def _torques_for(h, port, commands, enable=True, plant="base"):
    out = []
    h.feed("Slave_1001.enablePort", enable)
    h.feed("Slave_1002.enablePort", enable)
    for c in commands:
        h.feed(port, AnalogMsg(np.array(c, dtype=float)))
        h.step()
        out.append(h.comp.sim.plants[plant].torques.copy())
    return out


def test_analog_out_commands_are_rounded_then_clamped_before_the_amplifier(tmp_path):
    h = rig(tmp_path, bus_dict(base=scripted()))
    commands = [[0.4, -0.6], [0.5, 1.5], [123.49, -123.51], [2000.7, -2000.2], [5000.0, -1e9], [-18.0, -14.0]]
    got = _torques_for(h, "Slave_1001.analogOuts", commands)
    for (a, b), t in zip(commands, got):
        bits = [int(np.clip(np.rint(x), -2000, 2000)) for x in (a, b)]
        assert t[0] == pytest.approx(torque_of_bits(bits[0], 18), abs=1e-15)
        assert t[1] == pytest.approx(torque_of_bits(bits[1], 14), abs=1e-15)
    assert got[-1].tolist() == [0.0, 0.0]  # the scripts' compensation cancels the offsets


def test_pwm_commands_are_clamped_to_1000_bits_and_inverted(tmp_path):
    h = rig(tmp_path, bus_dict(torso=scripted(calipers=[0.3, 0.4])))
    commands = [[999.6, -1500.0, 7.0], [-204.6, 10.2], [1.0]]
    got = _torques_for(h, "Slave_1002.pwmDutyMotors", commands, plant="torso")
    assert got[0][0] == pytest.approx(torque_of_bits(1000, 0, PWM_VOLTS_PER_BIT))
    assert got[0][1] == pytest.approx(torque_of_bits(-1000, 0, PWM_VOLTS_PER_BIT))
    assert got[1][0] == pytest.approx(0.0292 * 10.0 * 1.0, rel=3e-3)  # -204.6 bits is +1 V
    assert got[1][0] == pytest.approx(torque_of_bits(-205, 0, PWM_VOLTS_PER_BIT))
    assert got[2][1] == 0.0  # a short vector: the missing channel is 0


def test_amplifier_offset_gives_torque_at_a_zero_command(tmp_path):
    h = rig(tmp_path, bus_dict(base=scripted()))
    t = _torques_for(h, "Slave_1001.analogOuts", [[0.0, 0.0]])[0]
    expect = [0.0292 * 10.0 * 18 * 5.0 / 2046, 0.0292 * 10.0 * 14 * 5.0 / 2046]
    assert t.tolist() == pytest.approx(expect)
    assert t[0] > 0.01  # a wheel creeps unless the offset is compensated


def test_amplifier_current_limit(tmp_path):
    d = bus_dict(base=scripted())
    d["defaults"]["TUeES030"]["amplifier"]["gain"] = 20.0
    h = rig(tmp_path, d)
    t = _torques_for(h, "Slave_1001.analogOuts", [[2000.0, -2000.0]])[0]
    assert t.tolist() == pytest.approx([0.0292 * 50.0, -0.0292 * 50.0])


def test_enable_false_forces_every_board_output_to_zero(tmp_path):
    h = rig(tmp_path, bus_dict(base=scripted(), torso=scripted()))
    big = [2000.0, -2000.0]
    h.feed("Slave_1001.analogOuts", AnalogMsg(np.array(big)))
    h.feed("Slave_1001.digitalOuts", DigitalMsg([True, True, True, True]))
    h.step(3)  # enable never written: off
    assert h.comp.sim.plants["base"].torques.tolist() == [0.0, 0.0]
    assert h.output("Slave_1001.currents").values.tolist() == [0.0, 0.0, 0.0]
    board = h.comp.sim.slaves[0]
    assert board.digital_outs == (False,) * 4
    h.feed("Slave_1001.enablePort", True)
    h.step()
    assert h.comp.sim.plants["base"].torques[0] == pytest.approx(torque_of_bits(2000, 18))
    assert board.digital_outs == (True,) * 4
    h.feed("Slave_1001.enablePort", False)
    h.feed("Slave_1002.pwmDutyMotors", AnalogMsg(np.array([500.0, 500.0])))
    h.step()
    assert h.comp.sim.plants["base"].torques.tolist() == [0.0, 0.0]  # offsets give nothing either
    assert h.comp.sim.plants["torso"].torques.tolist() == [0.0, 0.0]  # Slave_1002 never enabled
    assert board.digital_outs == (False,) * 4


def test_currents_report_the_amplifier_currents(tmp_path):
    h = rig(tmp_path, bus_dict(base=scripted()))
    _torques_for(h, "Slave_1001.analogOuts", [[300.0, -14.0], [300.0, -14.0]])
    amps = 10.0 * (300 + 18) * 5.0 / 2046
    assert h.output("Slave_1001.currents").values.tolist() == pytest.approx([amps, 0.0, 0.0])


def test_callipers_are_wired_swapped_quantised_and_wrapped(tmp_path):
    h = rig(tmp_path, bus_dict(torso=scripted(calipers=[0.3123456, 0.6600012])))
    h.step(2)
    legs, trunk = 0.3123456, 0.6600012
    got = h.output("Slave_1002.caliphers").values.tolist()
    assert got[0] == pytest.approx(round(trunk * 1e5) % 65536 * 1e-5, abs=1e-12)  # the trunk's, wrapped
    assert got[1] == pytest.approx(0.31235, abs=1e-12)  # the legs', to 0.01 mm
    assert got[0] < 0.1  # InitCalipherToSpindle adds 0.65536 below 0.1 m
    assert got[0] + 0.65536 == pytest.approx(trunk, abs=5e-6)


def test_force_sensors_carry_battery_thermistor_and_emergency_line(tmp_path):
    h = rig(tmp_path, bus_dict())
    h.step(2)
    battery, thermistor, estop = h.output("Slave_1001.forceSensors").values.tolist()
    assert battery == pytest.approx(adc_volts(2.45))
    assert thermistor == pytest.approx(3.3)  # 22 C saturates the ADC: reads ~22.85 C
    assert thermistor_temperature(thermistor) == pytest.approx(22.85, abs=0.05)
    assert estop == pytest.approx(adc_volts(3.0)) and estop > 2.0
    assert h.output("Slave_1001.positionSensors").values.tolist() == [0.0, 0.0, 0.0]
    assert h.output("Slave_1001.analogIns").values.tolist() == [0.0, 0.0]
    assert h.output("Slave_1001.digitalIns").values == [False] * 4


def test_thermistor_follows_a_first_order_heating_by_the_squared_current(tmp_path):
    d = bus_dict(base=scripted())
    d["slaves"]["Slave_1001"]["force_sensors"][1]["time_constant"] = 0.2
    h = rig(tmp_path, d)
    h.feed("Slave_1001.enablePort", True)
    h.feed("Slave_1001.analogOuts", AnalogMsg(np.array([187.0, 0.0])))
    readings = []
    for _ in range(400):
        h.step()
        readings.append(h.output("Slave_1001.forceSensors").values[1])
    current = 10.0 * (187 + 18) * 5.0 / 2046
    rise = 6.6 * 0.3 * current ** 2
    # the reading of cycle k shows the temperature after k cycles of heating
    for k in (150, 250, 399):
        temp = 22.0 + rise * (1 - math.exp(-k * DT / 0.2))
        if thermistor_volts(temp) < 3.3:  # above ~22.85 C the ADC reads it
            assert thermistor_temperature(readings[k]) == pytest.approx(temp, abs=0.05)
    assert thermistor_temperature(readings[-1]) > 30.0  # the base script would trip


def test_time_stamp_counts_board_milliseconds(tmp_path):
    h = rig(tmp_path, bus_dict(delay_sensors=2))
    h.step(10)
    stamps = [m.value for m in h.outputs("Slave_1001.timeStamp")]
    assert stamps == [0, 0] + list(range(0, 8))  # sampled two cycles before it is written


def test_wrong_size_and_type_of_commands_do_not_crash(tmp_path, caplog):
    h = rig(tmp_path, bus_dict(base=scripted()))
    h.feed("Slave_1001.enablePort", True)
    h.feed("Slave_1001.analogOuts", AnalogMsg(np.array([100.0, 0.0, 5.0, 5.0])))
    h.step()
    assert h.comp.sim.plants["base"].torques[0] == pytest.approx(torque_of_bits(100, 18))
    h.feed("Slave_1001.analogOuts", AnalogMsg(values=None))
    h.step()
    assert h.comp.state.name == "Running"
    assert any("extra ones are ignored" in r.getMessage() for r in caplog.records)
