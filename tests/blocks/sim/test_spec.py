"""The bus description: SERGIO's bus.yaml reads as the contract says; errors name the key."""
from __future__ import annotations

import copy
import re
from pathlib import Path

import pytest
import yaml

from blocks.sim.spec import BusSpecError, ES030Spec, load_bus_spec, parse_bus_spec
from simbus_testkit import bus_dict, write_bus

SERGIO_BUS = Path(__file__).resolve().parents[3] / "sergio" / "bus.yaml"


def test_sergio_bus_matches_the_contract():
    spec = load_bus_spec(str(SERGIO_BUS))
    assert [s.name for s in spec.slaves] == ["Slave_1001", "Slave_1002", "Slave_1003", "Slave_1004", "Slave_1005"]
    assert [s.device for s in spec.slaves] == ["TUeES030", "TUeES030", "TUeES030", "EL2008", "DynamixelBridge"]
    base = [d for s in spec.slaves[:2] for d in s.drives]
    assert [d.target for d in base] == ["wheel1", "wheel2", "wheel3", "wheel4"]
    assert [d.offset_bits for d in base] == [18, 14, 8, 8]  # the scripts compensate (-18, -14, -8, -8)
    for d in base:
        assert d.output == "analogOuts" and d.clamp_bits == 2000
        assert d.volts_per_bit == pytest.approx(5.0 / 2046)
        assert (d.amp_gain, d.amp_limit, d.torque_constant) == (10.0, 50.0, 0.0292)
    torso = spec.slaves[2]
    assert [d.target for d in torso.drives] == ["legs", "trunk"]
    assert all(d.output == "pwmDutyMotors" and d.clamp_bits == 1000 for d in torso.drives)
    assert torso.drives[0].volts_per_bit == pytest.approx(-5.0 / 1023)
    assert [c.target for c in torso.caliphers] == ["trunk", "legs"]  # wired swapped
    assert all(c.resolution == 1e-5 and c.bits == 16 for c in torso.caliphers)
    assert all(e.counts_per_rev == 2000 and e.bits == 16 for s in spec.slaves[:3] for e in s.encoders if e)
    force = [a.kind for a in spec.slaves[0].analog["forceSensors"]]
    assert force == ["battery", "thermistor", "emergency"]
    assert [a.kind for a in spec.slaves[1].analog["forceSensors"]] == ["emergency"] * 3
    assert spec.emergency_lines == ("ebutton1", "ebutton2", "ebutton3", "ebutton4")
    assert spec.slaves[3].brakes == ((0, "legs"), (1, "trunk"))
    assert (spec.burst_min, spec.burst_max) == (1, 4)
    assert spec.watchdog == 0.1
    assert spec.plants["base"].params == str(SERGIO_BUS.parent / "params" / "base.yaml")


def test_every_number_in_sergio_bus_has_a_unit_or_source_comment_nearby():
    lines = SERGIO_BUS.read_text().splitlines()
    for i, line in enumerate(lines):
        code = line.split("#")[0]
        if not re.search(r":\s*-?\d|\[\s*-?\d", code) or "#" in line:
            continue
        context = lines[max(0, i - 6):i]
        assert any(c.strip().startswith("#") or "#" in c for c in context), f"line {i + 1}: {line}"


def _error(d):
    with pytest.raises(BusSpecError) as e:
        parse_bus_spec(d, "test.yaml")
    return str(e.value)


@pytest.mark.parametrize("change, words", [
    (lambda d: d.pop("plants"), ["plants", "at least one plant"]),
    (lambda d: d["targets"]["wheel1"].update(plant="arm"), ["targets.wheel1.plant", "'arm'"]),
    (lambda d: d["process_data"].update(frame_loss_probability=2.0), ["frame_loss_probability", "at most 1"]),
    (lambda d: d["process_data"].update(frame_loss_burst=[3, 1]), ["frame_loss_burst", "[3, 1]"]),
    (lambda d: d["process_data"].update(watchdog=-0.1), ["process_data.watchdog", "-0.1"]),
    (lambda d: d["slaves"]["Slave_1001"]["drives"][0].update(channel=2), ["drives[0].channel", "0..1"]),
    (lambda d: d["slaves"]["Slave_1001"]["drives"][0].update(output="pwm"), ["drives[0].output", "'pwm'"]),
    (lambda d: d["slaves"]["Slave_1001"].update(encoders=["wheel1"] * 4), ["Slave_1001.encoders", "at most 3"]),
    (lambda d: d["slaves"]["Slave_1002"].update(caliphers=["wheel1"]), ["caliphers[0]", "no calliper index"]),
    (lambda d: d["slaves"]["Slave_1001"]["force_sensors"][0].update(kind="solar"), ["force_sensors[0].kind", "solar"]),
    (lambda d: d["slaves"]["Slave_1001"]["force_sensors"][1].update(time_constant="long"), ["time_constant", "'long'"]),
    (lambda d: d["slaves"]["Slave_1003"].update(brakes={9: "legs"}), ["Slave_1003.brakes", "bit 9"]),
    (lambda d: d["defaults"]["TUeES030"]["amplifier"].pop("gain"), ["drives[0].amplifier_gain", "missing"]),
])
def test_errors_name_the_file_and_the_key(change, words):
    d = copy.deepcopy(bus_dict())
    change(d)
    msg = _error(d)
    assert msg.startswith("bus file test.yaml: ")
    for w in words:
        assert w in msg, msg


def test_per_drive_values_override_the_board_defaults(tmp_path):
    d = bus_dict()
    d["slaves"]["Slave_1001"]["drives"][1].update(amplifier_gain=5.0, sign=-1.0, offset_volts=0.01)
    spec = load_bus_spec(write_bus(tmp_path, d))
    drives = spec.slaves[0].drives
    assert isinstance(spec.slaves[0], ES030Spec)
    assert (drives[0].amp_gain, drives[1].amp_gain, drives[1].sign) == (10.0, 5.0, -1.0)
    assert drives[1].offset_bits == pytest.approx(14 + 0.01 / (5.0 / 2046))  # volts folded into bits


def test_params_paths_are_relative_to_the_bus_file(tmp_path):
    d = bus_dict()
    d["plants"]["base"]["params"] = "params/base.yaml"
    spec = load_bus_spec(write_bus(tmp_path, d))
    assert spec.plants["base"].params == str(tmp_path.resolve() / "params" / "base.yaml")


def test_not_yaml_and_missing_files(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("slaves: [unclosed")
    with pytest.raises(BusSpecError) as e:
        load_bus_spec(str(bad))
    assert "bad.yaml" in str(e.value) and "not valid YAML" in str(e.value)
    with pytest.raises(BusSpecError) as e:
        load_bus_spec(str(tmp_path / "none.yaml"))
    assert "no such file" in str(e.value)
    assert yaml.safe_load(SERGIO_BUS.read_text())  # and ours is valid
