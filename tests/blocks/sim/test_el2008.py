"""The simulated EL2008 digital outputs: fail-safe torso brakes."""
from __future__ import annotations

import numpy as np

from deployer.core.msgs import AnalogMsg, DigitalMsg

from simbus_testkit import bus_dict, rig, scripted


def _brakes(h):
    return h.comp.sim.plants["torso"].brakes.tolist()


def test_brakes_hold_until_their_bit_powers_them(tmp_path):
    h = rig(tmp_path, bus_dict(torso=scripted()))
    h.step(2)
    assert _brakes(h) == [True, True]  # never written: unpowered, holding
    h.feed("Slave_1003.bits", DigitalMsg([True, False, False, False, False, False, False, False]))
    h.step()
    assert _brakes(h) == [False, True]  # bit 0 releases the legs
    h.feed("Slave_1003.bits", DigitalMsg([True, True]))  # short: the other bits are off
    h.step()
    assert _brakes(h) == [False, False]
    h.feed("Slave_1003.bits", DigitalMsg([False] * 8))
    h.step()
    assert _brakes(h) == [True, True]


def test_engaged_brakes_hold_the_stand_in_plant(tmp_path):
    d = bus_dict()
    d["plants"]["torso"]["overrides"]["load_torque"] = [0.05, 0.05]  # gravity pulls
    h = rig(tmp_path, d)
    h.feed("Slave_1002.enablePort", False)
    h.step(50)
    assert h.comp.sim.plants["torso"].angles.tolist() == [0.0, 0.0]
    h.feed("Slave_1003.bits", DigitalMsg([True, True]))
    h.step(50)
    assert np.all(h.comp.sim.plants["torso"].angles < 0)  # released and unpowered: it sags


def test_brake_released_fault_overrides_the_bit(tmp_path):
    h = rig(tmp_path, bus_dict(torso=scripted()))
    h.comp.operation("injectFault")("brake_released", "trunk", 0.005, 0.003)
    seen = []
    for _ in range(10):
        h.step()
        seen.append(_brakes(h))
    assert seen == [[True, True]] * 5 + [[True, False]] * 3 + [[True, True]] * 2


def test_emergency_stop_cuts_power_and_engages_the_brakes(tmp_path):
    h = rig(tmp_path, bus_dict(torso=scripted()))
    h.comp.operation("injectFault")("emergency_pressed", "ebutton1", 0.003, 0.002)
    h.feed("Slave_1003.bits", DigitalMsg([True, True]))
    h.feed("Slave_1002.enablePort", True)
    h.feed("Slave_1002.pwmDutyMotors", AnalogMsg(np.array([-300.0, 300.0])))
    brakes, torques, estop = [], [], []
    for _ in range(7):
        h.step()
        brakes.append(_brakes(h))
        torques.append(h.comp.sim.plants["torso"].torques.tolist())
        estop.append(h.output("Slave_1001.forceSensors").values[2])
    assert brakes == [[False, False]] * 3 + [[True, True]] * 2 + [[False, False]] * 2
    assert [t == [0.0, 0.0] for t in torques] == [False] * 3 + [True] * 2 + [False] * 2
    assert [v < 2.0 for v in estop] == [False] * 3 + [True] * 2 + [False] * 2
