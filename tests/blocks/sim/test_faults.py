"""Fault injection: exact windows in cycles, each kind's effect, plant faults, clearing."""
from __future__ import annotations

import math

import numpy as np
import pytest

from deployer.core import DeployerError
from deployer.core.msgs import AnalogMsg

from blocks.sim.faults import Fault, FaultSchedule, FaultState
from simbus_testkit import bus_dict, counts, rig, scripted, torque_of_bits

DT = 0.001


def test_a_window_covers_exactly_its_cycles():
    f = Fault("frame_loss", "Slave_1001", 9.0, 0.004, math.nan)
    ticks = [k for k in range(8990, 9010) if f.covers(k * 1_000_000 / 1e9)]
    assert ticks == [9000, 9001, 9002, 9003]  # the thesis's four missed packets at 9 s
    assert not Fault("x", "y", 1.0, 0.0, 0.0).covers(1.0)  # zero duration: never


def test_fault_state_sums_magnitudes_and_ignores_plant_faults():
    s = FaultSchedule()
    s.add(Fault("encoder_jump", "wheel1", 0.0, 1.0, 10.0))
    s.add(Fault("encoder_jump", "wheel1", 0.5, 1.0, 5.0))
    s.add(Fault("wheel_blocked", "wheel1", 0.0, 1.0, math.nan, plant="base"))

    class P:
        calls = []

        def inject(self, kind, target, active):
            self.calls.append((kind, target, active))
            return True
    plants = {"base": P()}
    assert s.update(0.7, plants).get("encoder_jump", "wheel1") == 15.0
    assert not s.update(0.7, plants).has("wheel_blocked", "wheel1")
    assert s.update(1.2, plants).get("encoder_jump", "wheel1") == 5.0
    assert P.calls == [("wheel_blocked", "wheel1", True), ("wheel_blocked", "wheel1", False)]
    assert not FaultState().any


def _encoder_run(tmp_path, kind, magnitude=math.nan):
    h = rig(tmp_path, bus_dict(base=scripted(velocity=[5.0, 5.0])))
    h.comp.operation("injectFault")(kind, "wheel1", 0.010, 0.010, magnitude)
    h.step(30)
    return [m.value for m in h.outputs("Slave_1001.encoder1")], [m.value for m in h.outputs("Slave_1001.encoder2")]


def test_encoder_freeze_stops_the_counter_and_the_missed_counts_stay_missed(tmp_path):
    enc1, enc2 = _encoder_run(tmp_path, "encoder_freeze")
    true = [counts(5.0 * k * DT) for k in range(30)]
    assert enc1[:10] == true[:10]
    assert enc1[10:20] == [true[9]] * 10
    missed = true[19] - true[9]
    assert enc1[20:] == [(t - missed) % 65536 for t in true[20:]]
    assert enc2 == true  # only the target is affected


def test_encoder_jump_offsets_the_reading_during_the_window(tmp_path):
    enc1, _ = _encoder_run(tmp_path, "encoder_jump", -300.0)
    true = [counts(5.0 * k * DT) for k in range(30)]
    assert enc1 == [(t - 300 if 10 <= k < 20 else t) % 65536 for k, t in enumerate(true)]


def test_encoder_fault_on_a_slave_hits_all_its_encoders(tmp_path):
    h = rig(tmp_path, bus_dict(base=scripted(velocity=[5.0, 5.0])))
    h.comp.operation("injectFault")("encoder_jump", "Slave_1001", 0.0, 1.0)  # magnitude: 1000 default
    h.step(3)
    true = counts(5.0 * 2 * DT)
    assert h.output("Slave_1001.encoder1").value == true + 1000
    assert h.output("Slave_1001.encoder2").value == true + 1000


def _torque_run(tmp_path, kind, magnitude=math.nan, n=8):
    h = rig(tmp_path, bus_dict(base=scripted()))
    h.comp.operation("injectFault")(kind, "wheel2", 0.003, 0.002, magnitude)
    h.feed("Slave_1001.enablePort", True)
    h.feed("Slave_1001.analogOuts", AnalogMsg(np.array([-18.0, 200.0])))
    currents = []
    for _ in range(n):
        h.step()
        currents.append(h.output("Slave_1001.currents").values[1])
    return [t[1] for t in h.comp.sim.plants["base"].torque_log], currents


def test_motor_disconnected_gives_no_current_during_the_window(tmp_path):
    torques, currents = _torque_run(tmp_path, "motor_disconnected")
    normal = torque_of_bits(200, 14)
    assert torques == pytest.approx([normal] * 3 + [0.0] * 2 + [normal] * 3)
    # the current of cycle k is sampled before cycle k's command acts
    assert [c == 0.0 for c in currents] == [True] + [False] * 3 + [True] * 2 + [False] * 2


def test_amplifier_offset_adds_bits_during_the_window(tmp_path):
    torques, _ = _torque_run(tmp_path, "amplifier_offset", 50.0)
    assert torques == pytest.approx([torque_of_bits(200, 14)] * 3 + [torque_of_bits(250, 14)] * 2
                                    + [torque_of_bits(200, 14)] * 3)
    torques, _ = _torque_run(tmp_path, "amplifier_offset")  # the default, 100 bits
    assert torques[3] == pytest.approx(torque_of_bits(300, 14))


def test_heartbeat_loss_stops_only_the_time_stamp(tmp_path):
    h = rig(tmp_path, bus_dict())
    h.comp.operation("injectFault")("heartbeat_loss", "Slave_1002", 0.005, 0.010)
    h.step(20)
    assert [m.value for m in h.outputs("Slave_1002.timeStamp")] == list(range(5)) + list(range(15, 20))
    assert len(h.outputs("Slave_1002.encoder1")) == 20
    assert len(h.outputs("Slave_1001.timeStamp")) == 20


def test_calliper_wrong_offsets_the_reading(tmp_path):
    h = rig(tmp_path, bus_dict(torso=scripted(calipers=[0.3, 0.4])))
    h.comp.operation("injectFault")("calliper_wrong", "legs", 0.002, 0.001)
    h.step(4)
    legs = [m.values[1] for m in h.outputs("Slave_1002.caliphers")]
    trunk = [m.values[0] for m in h.outputs("Slave_1002.caliphers")]
    assert legs == pytest.approx([0.3, 0.3, 0.32, 0.3])
    assert trunk == pytest.approx([0.4] * 4)


def test_plant_faults_switch_on_and_off_at_the_window_edges(tmp_path):
    h = rig(tmp_path, bus_dict(base=scripted()))
    h.comp.operation("injectFault")("wheel_blocked", "wheel1", 0.004, 0.003)
    h.step(10)
    plant = h.comp.sim.plants["base"]
    assert plant.injections == [("wheel_blocked", "wheel1", True, 4), ("wheel_blocked", "wheel1", False, 7)]


def test_plant_kinds_are_those_the_plant_accepts(tmp_path):
    h = rig(tmp_path, bus_dict(base=scripted()))
    with pytest.raises(DeployerError) as e:
        h.comp.operation("injectFault")("wheel_lifted", "wheel1", 0.0, 1.0)  # ScriptedPlant: blocked only
    assert "fault wheel_lifted takes a target among legs, trunk; got 'wheel1'" in str(e.value)  # the torso's
    with pytest.raises(DeployerError) as e:
        h.comp.operation("injectFault")("wheel_flying", "wheel1", 0.0, 1.0)
    assert "unknown fault kind 'wheel_flying'" in str(e.value) and "encoder_freeze" in str(e.value)
    with pytest.raises(DeployerError) as e:
        h.comp.operation("injectFault")("wheel_blocked", "wheel7", 0.0, 1.0)
    assert "wheel1" in str(e.value) and "'wheel7'" in str(e.value)


def test_clear_faults_switches_active_plant_faults_off(tmp_path):
    h = rig(tmp_path, bus_dict(base=scripted()))
    h.comp.operation("injectFault")("wheel_blocked", "wheel2", 0.0, 10.0)
    h.comp.operation("injectFault")("frame_loss", "bus", 0.0, 10.0)
    h.step(3)
    assert h.outputs("Slave_1001.encoder1") == []
    h.comp.operation("clearFaults")()
    h.step(2)
    plant = h.comp.sim.plants["base"]
    assert plant.injections == [("wheel_blocked", "wheel2", True, 0), ("wheel_blocked", "wheel2", False, 3)]
    assert len(h.outputs("Slave_1001.encoder1")) == 2


def test_stand_in_plant_blocks_and_lifts_wheels(tmp_path):
    h = rig(tmp_path, bus_dict())
    h.comp.operation("injectFault")("wheel_blocked", "wheel1", 0.0, 1.0)
    h.comp.operation("injectFault")("wheel_lifted", "wheel2", 0.0, 1.0)
    h.feed("Slave_1001.enablePort", True)
    h.feed("Slave_1001.analogOuts", AnalogMsg(np.array([200.0, 200.0])))
    h.step(20)
    plant = h.comp.sim.plants["base"]
    assert plant.angles[0] == 0.0
    # lifted: a tenth of the inertia, so ten times the acceleration of a free wheel
    torque = torque_of_bits(200, 14)
    assert plant.velocities[1] == pytest.approx(torque / 1e-5 * 20 * DT)


def test_faults_do_not_shift_the_random_streams(tmp_path):
    def run(sub, with_fault):
        d = bus_dict(frame_loss_probability=0.05)
        d["defaults"]["TUeES030"]["current_noise"] = 0.1
        (tmp_path / sub).mkdir()
        h = rig(tmp_path / sub, d, seed=11)
        if with_fault:
            h.comp.operation("injectFault")("encoder_jump", "wheel1", 0.0, 1.0)
        h.step(200)
        return [m.values.tolist() for m in h.outputs("Slave_1002.currents")]
    assert run("a", False) == run("b", True)
