"""soem_master::SoemMasterComponent: services, lifecycle, cycle timing, loss, determinism."""
from __future__ import annotations

import logging
import math
import sys

import numpy as np
import pytest
import yaml

from deployer.core import (Activity, DeployerError, Engine, Input, NewData, Output, TaskContext,
                           component_type, connect)
from deployer.core.types import lookup_type
from deployer.core.msgs import AnalogMsg, EncoderMsg

from blocks.soem_master import soem_master_component as smc
from blocks.soem_master.soem_master_component import SoemMasterComponent
from simbus_testkit import bus_dict, counts, rig, scripted, torque_of_bits, write_bus

ES030_OUT = {"encoder1": "EncoderMsg", "encoder2": "EncoderMsg", "encoder3": "EncoderMsg",
             "digitalIns": "DigitalMsg", "currents": "AnalogMsg", "caliphers": "AnalogMsg",
             "forceSensors": "AnalogMsg", "positionSensors": "AnalogMsg", "analogIns": "AnalogMsg",
             "timeStamp": "EncoderMsg"}
ES030_IN = {"digitalOuts": "DigitalMsg", "pwmDutyMotors": "AnalogMsg", "analogOuts": "AnalogMsg",
            "enablePort": "bool"}


def test_registered_with_its_orocos_name_and_without_feedthrough():
    assert component_type("soem_master::SoemMasterComponent") is SoemMasterComponent
    assert SoemMasterComponent.feedthrough is False
    c = SoemMasterComponent("Soem")
    assert c.ifname == "eth0" and c.bus == "" and c.seed == -1


def test_configure_exposes_one_service_per_slave_with_the_contract_ports(tmp_path):
    h = rig(tmp_path, bus_dict())
    soem = h.comp
    assert list(soem.services) == ["Slave_1001", "Slave_1002", "Slave_1003", "Slave_1004"]
    for slave in ("Slave_1001", "Slave_1002"):
        ports = soem.services[slave].ports
        for name, typ in {**ES030_OUT, **ES030_IN}.items():
            assert ports[name].type == lookup_type(typ).name
            assert ports[name].full_name == f"Soem.{slave}.{name}"
        assert {n for n, p in ports.items() if p.direction == "out"} == set(ES030_OUT)
    assert soem.services["Slave_1003"].ports["bits"].type == lookup_type("DigitalMsg").name
    assert soem.services["Slave_1003"].ports["bits"].direction == "in"


def test_sergio_default_bus_configures_with_stand_in_plants(tmp_path):
    from sergio.bus import DEFAULT_BUS
    raw = yaml.safe_load(open(DEFAULT_BUS, encoding="utf-8"))
    for plant in raw["plants"].values():
        plant["class"] = "not_there.models:Missing"  # forces the documented fallback
    h = rig(tmp_path, raw)
    assert h.configured and h.started
    assert list(h.comp.services) == [f"Slave_100{i}" for i in range(1, 6)]
    assert h.comp.services["Slave_1004"].ports["bits"].type == lookup_type("DigitalMsg").name
    h.step(5)
    assert isinstance(h.output("Slave_1001.encoder1"), EncoderMsg)


def test_logs_once_that_the_simulated_bus_stands_in(tmp_path, caplog):
    caplog.set_level(logging.INFO, logger="deployer")
    h = rig(tmp_path, bus_dict())
    h.comp.stop()
    h.comp.cleanup()
    assert h.comp.configure()
    notes = [r for r in caplog.records if "no EtherCAT master on" in r.getMessage()
             and "using the simulated bus" in r.getMessage()]
    assert len(notes) == 1
    assert "eth0" in notes[0].getMessage()


def test_default_bus_comes_from_the_entry_point(tmp_path, monkeypatch):
    path = write_bus(tmp_path, bus_dict())

    class EP:
        name, value = "default", "x:y"

        def load(self):
            return path

    monkeypatch.setattr(smc, "entry_points", lambda group: [EP()] if group == smc.BUS_GROUP else [])
    c = SoemMasterComponent("Soem")
    Engine().add(c)
    assert c.configure(), c.last_error
    assert "Slave_1001" in c.services


def test_configure_fails_without_any_bus(monkeypatch):
    monkeypatch.setattr(smc, "entry_points", lambda group: [])
    c = SoemMasterComponent("Soem")
    assert not c.configure()
    assert "Soem" in c.last_error and "property bus" in c.last_error and "deployer.simulated_buses" in c.last_error


@pytest.mark.parametrize("change, words", [
    (lambda d: d["slaves"]["Slave_1001"]["drives"][0].update(target="wheel9"), ["wheel9", "drives[0].target"]),
    (lambda d: d["slaves"]["Slave_1001"].update(device="TUeES031"), ["TUeES031", "device"]),
    (lambda d: d["process_data"].update(delay_sensors=-1), ["delay_sensors", "-1"]),
    (lambda d: d["targets"]["wheel2"].update(motor=7), ["wheel2", "7"]),
    (lambda d: d["plants"].update(base={"class": "blocks.sim.plants:InertiaPlant", "overrides": {}}),
     ["n_motors"]),
])
def test_configure_fails_naming_component_property_and_value(tmp_path, change, words):
    d = bus_dict()
    change(d)
    h = rig(tmp_path, d)
    assert not h.configured
    err = h.comp.last_error
    assert err.startswith("Soem: property bus = ") and str(tmp_path) in err
    for w in words:
        assert w in err


def test_configure_fails_on_a_missing_bus_file_and_a_bad_seed(tmp_path):
    c = SoemMasterComponent("Soem")
    c.bus = str(tmp_path / "nope.yaml")
    assert not c.configure()
    assert "Soem" in c.last_error and "nope.yaml" in c.last_error and "no such file" in c.last_error
    c.bus = write_bus(tmp_path, bus_dict())
    c.seed = -5
    assert not c.configure()
    assert "Soem" in c.last_error and "seed" in c.last_error and "-5" in c.last_error


def test_start_needs_a_periodic_activity(tmp_path):
    c = SoemMasterComponent("Soem")
    Engine().add(c)
    c.bus = write_bus(tmp_path, bus_dict())
    assert c.configure()
    assert not c.start()
    assert "Soem" in c.last_error and "period" in c.last_error


def test_cleanup_removes_the_services_and_reconfigure_rebuilds_them(tmp_path):
    h = rig(tmp_path, bus_dict())
    h.comp.stop()
    assert h.comp.cleanup()
    assert not h.comp.services and h.comp.sim is None
    assert h.comp.configure()
    assert len(h.comp.all_ports()) == 2 * 14 + 1 + 4


class _PositionLoop(TaskContext):
    """P control of wheel 1 in counts, compensating the amplifier offset as the scripts do."""
    enc = Input("EncoderMsg", event=True)
    out = Output("AnalogMsg")
    enable = Output("bool")

    def update_hook(self):
        status, msg = self.enc.read()
        if status == NewData:
            pos = msg.value if msg.value < 32768 else msg.value - 65536
            self.out.write(AnalogMsg(np.array([1.0 * (1000 - pos) - 18.0, -14.0])))
            self.enable.write(True)


def test_closes_a_feedback_loop_without_an_algebraic_loop(tmp_path):
    d = bus_dict(base={"class": "blocks.sim.plants:InertiaPlant",
                       "overrides": {"n_motors": 2, "inertia": 1e-4, "viscous": 5e-3,
                                     "targets": {"wheel1": 0, "wheel2": 1}}},
                 delay_sensors=1)
    e = Engine()
    soem = e.add(SoemMasterComponent("Soem"))
    loop = e.add(_PositionLoop("Loop"))
    e.set_activity(soem, Activity(0.001))
    soem.bus = write_bus(tmp_path, d)
    assert soem.configure()
    connect(soem.services["Slave_1001"].ports["encoder1"], loop.enc)
    connect(loop.out, soem.services["Slave_1001"].ports["analogOuts"])  # both ways: a loop
    connect(soem.services["Slave_1001"].ports["enablePort"], loop.enable)  # input named first
    assert loop.configure() and soem.start() and loop.start()
    assert e.order() == ["Soem", "Loop"]
    e.run(1.0)
    final = soem.services["Slave_1001"].ports["encoder1"].last.value
    assert abs(final - 1000) <= 2
    assert e.exceptions == []


def test_frame_loss_writes_no_port_and_reads_no_command_but_the_plant_advances(tmp_path):
    d = bus_dict(base=scripted(velocity=[3.0, -2.0]))
    h = rig(tmp_path, d)
    assert h.comp.operation("injectFault")("frame_loss", "Slave_1001", 0.010, 0.004)
    h.feed("Slave_1001.enablePort", True)
    for k in range(30):
        if k == 11:  # sent during the loss: the boards get it only when frames arrive again
            h.feed("Slave_1001.analogOuts", AnalogMsg(np.array([500.0, 0.0])))
        h.step()
    lost = {10, 11, 12, 13}
    outputs = [p.path for p in h.comp.all_ports() if p.direction == "out"]
    assert outputs
    for path in outputs:
        assert len(h.outputs(path)) == 30 - len(lost), path
    enc = [m.value for m in h.outputs("Slave_1001.encoder1")]
    ticks = [k for k in range(30) if k not in lost]
    assert enc == [counts(3.0 * k * 0.001) & 0xFFFF for k in ticks]  # the plant kept moving
    torques = [t[0] for t in h.comp.sim.plants["base"].torque_log]
    assert torques[13] == pytest.approx(torque_of_bits(0, 18))
    assert torques[14] == pytest.approx(torque_of_bits(500, 18))
    assert h.comp.operation("lostFrames")() == 4


def test_random_frame_loss_comes_in_bursts_of_the_configured_length(tmp_path):
    h = rig(tmp_path, bus_dict(frame_loss_probability=0.01, frame_loss_burst=[4, 4]), seed=3)
    written = []
    for _ in range(3000):
        before = len(h.outputs("Slave_1001.timeStamp"))
        h.step()
        written.append(len(h.outputs("Slave_1001.timeStamp")) > before)
    runs, n = [], 0
    for w in written + [True]:
        if not w:
            n += 1
        elif n:
            runs.append(n)
            n = 0
    assert runs and all(r % 4 == 0 for r in runs)
    assert sum(runs) == h.comp.operation("lostFrames")()


@pytest.mark.parametrize("ds, dc", [(0, 0), (2, 3), (1, 0)])
def test_delays_are_exact_in_cycles(tmp_path, ds, dc):
    # command path: read in cycle k, acts on the plant in cycle k + dc
    h = rig(tmp_path, bus_dict(base=scripted(velocity=[2.0, 0.0]), delay_sensors=ds, delay_commands=dc))
    h.feed("Slave_1001.enablePort", True)
    h.feed("Slave_1001.analogOuts", AnalogMsg(np.array([-18.0, -14.0])))
    h.step(10)
    h.feed("Slave_1001.analogOuts", AnalogMsg(np.array([700.0, -14.0])))
    h.step(10)
    torques = [t[0] for t in h.comp.sim.plants["base"].torque_log]
    first = next(k for k, t in enumerate(torques) if t != 0.0)
    assert first == 10 + dc
    assert torques[first] == pytest.approx(torque_of_bits(700, 18))
    # sensor path: the value written in cycle k was sampled in cycle k - ds
    enc = [m.value for m in h.outputs("Slave_1001.encoder1")]
    for k in range(ds, 20):
        assert enc[k] == counts(2.0 * (k - ds) * 0.001) & 0xFFFF


@pytest.mark.parametrize("ds, dc", [(0, 0), (2, 3)])
def test_a_commands_effect_on_the_sensors_appears_dc_plus_one_plus_ds_cycles_later(tmp_path, ds, dc):
    h = rig(tmp_path, bus_dict(delay_sensors=ds, delay_commands=dc))
    h.feed("Slave_1001.enablePort", True)
    h.feed("Slave_1001.analogOuts", AnalogMsg(np.array([-18.0, -14.0])))
    h.step(10)
    h.feed("Slave_1001.analogOuts", AnalogMsg(np.array([2000.0, -14.0])))
    h.step(15)
    enc = [m.value for m in h.outputs("Slave_1001.encoder1")]
    assert enc[:10 + dc + 1 + ds] == [0] * (10 + dc + 1 + ds)
    assert enc[10 + dc + 1 + ds] != 0


def _noisy_run(tmp_path, seed, sub):
    d = bus_dict(frame_loss_probability=0.02, frame_loss_burst=[1, 4])
    d["defaults"]["TUeES030"]["adc"]["noise"] = 0.005
    d["defaults"]["TUeES030"]["current_noise"] = 0.1
    path = tmp_path / sub
    path.mkdir()
    h = rig(path, d, seed=seed)
    h.feed("Slave_1001.enablePort", True)
    for k in range(400):
        h.feed("Slave_1001.analogOuts", AnalogMsg(np.array([300.0 * math.sin(k / 20), 50.0])))
        h.step()
    def exact(sample):  # bytes of the floats: equal means bit-identical
        return sample.values.tobytes() if isinstance(sample, AnalogMsg) else repr(sample)
    return {p: [exact(s) for s in h.outputs(p)] for p in ("Slave_1001.currents", "Slave_1001.forceSensors",
                                                          "Slave_1001.encoder1", "Slave_1002.timeStamp")}


def test_same_seed_gives_bit_identical_runs_and_another_seed_differs(tmp_path):
    a = _noisy_run(tmp_path, 7, "a")
    b = _noisy_run(tmp_path, 7, "b")
    c = _noisy_run(tmp_path, 8, "c")
    assert a == b
    assert a["Slave_1001.currents"] != c["Slave_1001.currents"]
    assert len(a["Slave_1002.timeStamp"]) < 400  # frames were lost, identically


def test_seed_minus_one_derives_from_the_run_seed_and_the_name(tmp_path):
    def run(engine_seed, name):
        d = bus_dict()
        d["defaults"]["TUeES030"]["current_noise"] = 0.1
        e = Engine()
        e.seed = engine_seed
        c = e.add(SoemMasterComponent(name))
        e.set_activity(c, Activity(0.001))
        c.bus = write_bus(tmp_path, d, f"{engine_seed}{name}.yaml")
        assert c.configure() and c.start()
        for _ in range(5):
            e.step()
        return c.services["Slave_1001"].ports["currents"].last.values.tolist()
    assert run(1, "Soem") == run(1, "Soem")
    assert run(1, "Soem") != run(2, "Soem")
    assert run(1, "Soem") != run(1, "Soem2")


def test_fault_operations_fail_clearly_on_unknown_kinds_and_targets(tmp_path):
    h = rig(tmp_path, bus_dict())
    inject = h.comp.operation("injectFault")
    with pytest.raises(DeployerError) as e:
        inject("wheel_exploded", "wheel1", 1.0, 0.1)
    msg = str(e.value)
    assert "Soem.injectFault" in msg and "wheel_exploded" in msg
    for kind in ("frame_loss", "encoder_freeze", "encoder_jump", "wheel_blocked", "wheel_lifted",
                 "motor_disconnected", "amplifier_offset", "heartbeat_loss", "calliper_wrong", "brake_released"):
        assert kind in msg
    with pytest.raises(DeployerError) as e:
        inject("calliper_wrong", "wheel1", 1.0, 0.1)
    assert "legs" in str(e.value) and "trunk" in str(e.value) and "'wheel1'" in str(e.value)
    with pytest.raises(DeployerError) as e:
        inject("frame_loss", "bus", 1.0, -0.1)
    assert "duration" in str(e.value)
    with pytest.raises(DeployerError):
        inject("frame_loss", "bus", "soon", 0.1)  # argument types are checked


def test_list_and_clear_faults(tmp_path):
    h = rig(tmp_path, bus_dict())
    h.comp.operation("injectFault")("frame_loss", "Slave_1001", 9.0, 0.004)
    h.comp.operation("injectFault")("encoder_jump", "wheel2", 1.0, 2.0, 50.0)
    listed = h.comp.operation("listFaults")()
    assert len(listed) == 2
    assert "frame_loss on Slave_1001 from 9 s for 0.004 s" in listed[0]
    assert "magnitude 50" in listed[1]
    kinds = h.comp.operation("faultKinds")()
    assert any(k.startswith("brake_released: legs, trunk") for k in kinds)
    assert h.comp.operation("clearFaults")()
    assert h.comp.operation("listFaults")() == []


def test_fault_operations_need_a_configured_bus():
    c = SoemMasterComponent("Soem")
    with pytest.raises(DeployerError) as e:
        c.operation("injectFault")("frame_loss", "bus", 0.0, 1.0)
    assert "Soem.injectFault" in str(e.value) and "configured" in str(e.value)


def test_bad_command_data_is_logged_once_and_does_not_stop_the_bus(tmp_path, caplog):
    caplog.set_level(logging.WARNING, logger="deployer")
    h = rig(tmp_path, bus_dict())
    h.feed("Slave_1001.enablePort", True)
    for _ in range(3):
        h.feed("Slave_1001.analogOuts", AnalogMsg(np.array([float("nan"), 100.0])))
        h.step()
    torques = h.comp.sim.plants["base"].torques
    assert torques[0] == pytest.approx(torque_of_bits(0, 18))  # the board outputs 0 V; the offset stays
    assert torques[1] == pytest.approx(torque_of_bits(100, 14))
    warned = [r for r in caplog.records if "non-finite" in r.getMessage()]
    assert len(warned) == 1 and "Soem.Slave_1001" in warned[0].getMessage()
    assert h.comp.state.name == "Running"


def test_a_deployment_script_drives_it_as_the_real_scripts_do(tmp_path):
    from deployer.deployment import Deployer
    from deployer.script.interpreter import Interpreter
    e = Engine()
    interp = Interpreter(Deployer("HARDWARE", e))
    script = tmp_path / "soem.ops"
    script.write_text(f"""import("soem_master")
loadComponent("Soem", "soem_master::SoemMasterComponent")
setActivity("Soem", 0.001, HighestPriority, ORO_SCHED_RT)
Soem.ifname = "enp3s0"
Soem.bus = "{write_bus(tmp_path, bus_dict())}"
Soem.seed = 3
Soem.configure
Soem.start()
Soem.injectFault("frame_loss", "Slave_1001", 0.5, 0.004)
Soem.injectFault("encoder_jump", "wheel1", 0.5, 0.004, 20.0)
""")
    interp.run_file(script)
    soem = e.components["Soem"]
    assert soem.state.name == "Running" and soem.ifname == "enp3s0"
    e.run(0.51)
    assert soem.operation("lostFrames")() == 4
    assert len(soem.operation("listFaults")()) == 2


class _FakeSlave:
    def __init__(self, name, n_in, n_out):
        self.name, self.input, self.output = name, bytes(n_in), bytes(n_out)


class _FakeMaster:
    wkc = 3

    def __init__(self):
        import struct
        self.slaves = [_FakeSlave("TUeES030", 40, 20), _FakeSlave("EL2008", 0, 1)]
        self.slaves[0].input = struct.pack("<BB3H3H2H3H3H2HBH", 0, 0, 123, 65535, 0, 1000, 0, 0,
                                           31234, 0, 4095, 0, 0, 0, 0, 0, 0, 0, 0b0101, 77)
        self.sent = 0

    def open(self, ifname):
        self.ifname = ifname

    def config_init(self):
        return len(self.slaves)

    def config_map(self):
        pass

    def write_state(self):
        pass

    def send_processdata(self):
        self.sent += 1

    def receive_processdata(self, timeout):
        return self.wkc

    def close(self):
        pass


def test_real_hardware_path_with_a_fake_pysoem(monkeypatch):
    import types
    fake = types.ModuleType("pysoem")
    fake.Master, fake.OP_STATE, fake.INIT_STATE = _FakeMaster, 8, 1
    monkeypatch.setitem(sys.modules, "pysoem", fake)
    monkeypatch.setattr("blocks.soem_master.hardware.pysoem_installed", lambda: True)
    e = Engine()
    soem = e.add(SoemMasterComponent("Soem"))
    e.set_activity(soem, Activity(0.001))
    soem.ifname = "lo"  # an interface that exists on any Linux machine
    assert soem.configure(), soem.last_error
    assert soem.sim is None and list(soem.services) == ["Slave_1001", "Slave_1002"]
    feed = e.add(TaskContext("Feed"))
    aout = feed.add_output("aout", "AnalogMsg")
    en = feed.add_output("en", "bool")
    connect(aout, soem.services["Slave_1001"].ports["analogOuts"])
    connect(en, soem.services["Slave_1001"].ports["enablePort"])
    assert soem.start()
    aout.write(AnalogMsg(np.array([2500.0, -7.4])))
    en.write(True)
    e.step()
    ports = soem.services["Slave_1001"].ports
    assert ports["encoder1"].last.value == 123 and ports["encoder2"].last.value == 65535
    assert ports["caliphers"].last.values[0] == pytest.approx(0.31234)
    assert ports["forceSensors"].last.values[0] == pytest.approx(3.3)
    assert ports["digitalIns"].last.values == [True, False, True, False]
    import struct
    out = struct.unpack("<BB3h3h2h", soem.hardware.master.slaves[0].output)
    assert out[0] == 1 and out[-2:] == (2000, -7)
    soem.hardware.master.wkc = 0  # receive fails: no slave updated, still sent
    ports["encoder1"].last = None
    e.step()
    assert ports["encoder1"].last is None and soem.operation("lostFrames")() == 1
    assert soem.hardware.master.sent == 3  # one at configure, one per cycle
    with pytest.raises(DeployerError):
        soem.operation("injectFault")("frame_loss", "bus", 0.0, 1.0)


def test_physics_overrides_reach_the_plants():
    soem = SoemMasterComponent("Soem")
    soem.physics = ["base.config=air", "torso.model=design"]
    assert soem.configure(), soem.last_error
    base, torso = soem.sim.plants["base"], soem.sim.plants["torso"]
    assert type(base).__name__ == "MecanumBase" and type(torso).__name__ == "Torso"
    assert base.air and torso.params["model"] == "design"


def test_physics_override_errors_name_the_entry():
    soem = SoemMasterComponent("Soem")
    soem.physics = ["bsae.config=air"]
    assert not soem.configure()
    assert "property physics names plant 'bsae'" in soem.last_error and "did you mean: base" in soem.last_error
    soem.physics = ["config=air"]
    assert not soem.configure()
    assert "expected 'plant.param=value'" in soem.last_error
    soem.physics = ["base.nonsense=1"]
    assert not soem.configure()
    assert "nonsense" in soem.last_error
