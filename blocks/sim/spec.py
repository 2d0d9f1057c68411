"""The bus description: a YAML file read into frozen dataclasses, checked with messages
that name the file and the key.

The description is separate from the running bus (``blocks.sim.bus.SimBus``), so one
description can drive many simulations. The schema is documented in
``docs/components/soem_master.md``; ``sergio/bus.yaml`` is the worked example.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

#: Device names accepted in ``slaves.<name>.device``.
DEVICES = ("TUeES030", "EL2008", "DynamixelBridge")
#: Kinds of a TUeES030 analog input channel (forceSensors, positionSensors, analogIns).
ANALOG_KINDS = ("none", "constant", "battery", "thermistor", "emergency", "sensor")
#: TUeES030 channel counts (tue-interfaces.md: 3 encoders, 4 digital inputs, 2 callipers;
#: the board's PDO has 3 PWM, 2 analog out, 3 force, 3 position, 2 analog in channels).
ES030_SIZES = {"encoders": 3, "caliphers": 2, "forceSensors": 3, "positionSensors": 3,
               "analogIns": 2, "digitalIns": 4, "digitalOuts": 4, "pwmDutyMotors": 3,
               "analogOuts": 2, "currents": 3}


class BusSpecError(ValueError):
    """The bus YAML is malformed; the message names the file and the key."""


@dataclass(frozen=True)
class PlantSpec:
    """One plant: ``class`` (module:Class), its ``params`` file, ``overrides`` and the
    ``fallback`` parameters of the built-in InertiaPlant."""
    name: str
    class_: str
    params: str | None
    overrides: dict | None
    fallback: dict | None


@dataclass(frozen=True)
class TargetSpec:
    """A named actuator/sensor point (``wheel1``, ``legs``): a plant motor, optionally
    with the index of its calliper in the plant's calliper sensor."""
    name: str
    plant: str
    motor: int
    calliper: int | None = None


@dataclass(frozen=True)
class DriveSpec:
    """A board output driving a motor through a current amplifier."""
    output: str            # "analogOuts" or "pwmDutyMotors"
    channel: int           # 0-based index in that port's vector (and in ``currents``)
    target: str
    volts_per_bit: float   # [V/bit], signed (the torso PWM is inverted)
    clamp_bits: int        # [bits]
    amp_gain: float        # [A/V]
    amp_limit: float       # [A]
    torque_constant: float # [Nm/A]
    offset_bits: float     # [bits] amplifier reference offset, in command bits (offset_volts folded in)
    sign: float = 1.0      # [-] wiring polarity


@dataclass(frozen=True)
class EncoderSpec:
    """An encoder input: counts of the target's motor shaft."""
    target: str
    counts_per_rev: float
    bits: int
    sign: float = 1.0
    initial: int = 0


@dataclass(frozen=True)
class CalliperSpec:
    """A calliper input reading entry ``index`` of the target plant's calliper sensor."""
    target: str
    sensor: str
    index: int
    resolution: float
    bits: int


@dataclass(frozen=True)
class AnalogInSpec:
    """One ADC channel; ``kind`` says what it measures, ``params`` the kind's numbers."""
    kind: str
    params: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ES030Spec:
    """A TUeES030 I/O board."""
    name: str
    drives: tuple[DriveSpec, ...]
    encoders: tuple[EncoderSpec | None, ...]
    caliphers: tuple[CalliperSpec | None, ...]
    analog: dict  # port name -> tuple[AnalogInSpec, ...]
    digital_ins: tuple[bool, ...]
    adc_full_scale: float
    adc_bits: int
    adc_noise: float
    current_noise: float
    device: str = "TUeES030"


@dataclass(frozen=True)
class EL2008Spec:
    """A Beckhoff 8-bit digital output terminal; ``brakes`` maps bit -> target whose
    brake that bit powers (true = powered = released)."""
    name: str
    n_bits: int
    brakes: tuple[tuple[int, str], ...]
    device: str = "EL2008"


@dataclass(frozen=True)
class DynamixelSpec:
    """The Dynamixel bridge stand-in: servos moving at ``max_speed`` to their goals."""
    name: str
    servos: tuple[str, ...]
    max_speed: float
    initial: tuple[float, ...]
    device: str = "DynamixelBridge"


SlaveSpec = ES030Spec | EL2008Spec | DynamixelSpec


@dataclass(frozen=True)
class BusSpec:
    """The whole bus: plants, targets, slaves in bus order, process-data timing."""
    path: str
    plants: dict
    targets: dict
    slaves: tuple
    delay_sensors: int
    delay_commands: int
    frame_loss_probability: float
    burst_min: int
    burst_max: int
    watchdog: float
    emergency_cuts_power: bool
    emergency_lines: tuple[str, ...]
    fault_magnitudes: dict


class _Reader:
    """Typed access to a YAML mapping with error messages naming file and key."""

    def __init__(self, path: str) -> None:
        self.path = path

    def fail(self, key: str, msg: str) -> BusSpecError:
        return BusSpecError(f"bus file {self.path}: {key}: {msg}")

    def mapping(self, value: Any, key: str) -> dict:
        if value is None:
            return {}
        if not isinstance(value, dict):
            raise self.fail(key, f"expected a mapping, got {type(value).__name__}")
        return value

    def number(self, m: dict, k: str, key: str, default: float | None = None,
               minimum: float | None = None) -> float:
        v = m.get(k, default)
        if v is None:
            raise self.fail(f"{key}.{k}", "missing")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.fail(f"{key}.{k}", f"expected a finite number, got {v!r}")
        if minimum is not None and v < minimum:
            raise self.fail(f"{key}.{k}", f"must be at least {minimum}, got {v!r}")
        return float(v)

    def integer(self, m: dict, k: str, key: str, default: int | None = None,
                minimum: int | None = None) -> int:
        v = m.get(k, default)
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(f"{key}.{k}", f"expected an integer, got {v!r}")
        if minimum is not None and v < minimum:
            raise self.fail(f"{key}.{k}", f"must be at least {minimum}, got {v!r}")
        return v

    def string(self, m: dict, k: str, key: str, default: str | None = None) -> str:
        v = m.get(k, default)
        if not isinstance(v, str):
            raise self.fail(f"{key}.{k}", f"expected a string, got {v!r}")
        return v

    def target(self, name: Any, key: str, targets: dict) -> str:
        if not isinstance(name, str) or name not in targets:
            raise self.fail(key, f"{name!r} is not a target (known: {', '.join(sorted(targets)) or 'none'})")
        return name


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = v
    return out


def _resolve(path_text: str | None, base_dir: Path) -> str | None:
    """A params path: absolute as given, else relative to the bus file, else to the
    working directory when only that exists."""
    if not path_text:
        return None
    p = Path(path_text)
    if p.is_absolute():
        return str(p)
    beside = base_dir / p
    if beside.exists() or not p.exists():
        return str(beside)
    return str(p.resolve())


def load_bus_spec(path: str) -> BusSpec:
    """Read and check the bus YAML at ``path``."""
    p = Path(path)
    if not p.is_file():
        raise BusSpecError(f"bus file {path}: no such file")
    try:
        raw = yaml.safe_load(p.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise BusSpecError(f"bus file {path}: not valid YAML: {exc}") from None
    return parse_bus_spec(raw, str(p), p.resolve().parent)


def parse_bus_spec(raw: Any, path: str = "<dict>", base_dir: Path | None = None) -> BusSpec:
    """Check a bus description already read from YAML (``path`` only names it in errors)."""
    r = _Reader(path)
    base_dir = base_dir or Path.cwd()
    top = r.mapping(raw, "top level")

    plants: dict[str, PlantSpec] = {}
    for name, ps in r.mapping(top.get("plants"), "plants").items():
        key = f"plants.{name}"
        ps = r.mapping(ps, key)
        fallback = ps.get("fallback")
        if fallback is not None:
            fallback = r.mapping(fallback, f"{key}.fallback")
        overrides = ps.get("overrides")
        if overrides is not None:
            overrides = r.mapping(overrides, f"{key}.overrides")
        plants[str(name)] = PlantSpec(str(name), r.string(ps, "class", key, ""),
                                      _resolve(ps.get("params"), base_dir), overrides, fallback)
    if not plants:
        raise r.fail("plants", "at least one plant is needed")

    targets: dict[str, TargetSpec] = {}
    for name, ts in r.mapping(top.get("targets"), "targets").items():
        key = f"targets.{name}"
        ts = r.mapping(ts, key)
        plant = r.string(ts, "plant", key)
        if plant not in plants:
            raise r.fail(f"{key}.plant", f"{plant!r} is not a plant (known: {', '.join(plants)})")
        cal = ts.get("calliper")
        targets[str(name)] = TargetSpec(str(name), plant, r.integer(ts, "motor", key, minimum=0),
                                        None if cal is None else r.integer(ts, "calliper", key, minimum=0))

    pd = r.mapping(top.get("process_data"), "process_data")
    delay_sensors = r.integer(pd, "delay_sensors", "process_data", 0, minimum=0)
    delay_commands = r.integer(pd, "delay_commands", "process_data", 0, minimum=0)
    prob = r.number(pd, "frame_loss_probability", "process_data", 0.0, minimum=0.0)
    if prob > 1.0:
        raise r.fail("process_data.frame_loss_probability", f"must be at most 1, got {prob}")
    burst = pd.get("frame_loss_burst", [1, 1])
    if (not isinstance(burst, list) or len(burst) != 2
            or not all(isinstance(b, int) and not isinstance(b, bool) for b in burst)
            or burst[0] < 1 or burst[1] < burst[0]):
        raise r.fail("process_data.frame_loss_burst", f"expected [min, max] cycles with 1 <= min <= max, got {burst!r}")
    watchdog = r.number(pd, "watchdog", "process_data", 0.0, minimum=0.0)

    em = r.mapping(top.get("emergency"), "emergency")
    cuts = em.get("cuts_power", True)
    if not isinstance(cuts, bool):
        raise r.fail("emergency.cuts_power", f"expected true or false, got {cuts!r}")
    em_volts = (r.number(em, "released_volts", "emergency", 3.0), r.number(em, "pressed_volts", "emergency", 0.0))

    defaults = r.mapping(top.get("defaults"), "defaults")
    slaves: list = []
    lines: list[str] = []
    for name, ss in r.mapping(top.get("slaves"), "slaves").items():
        key = f"slaves.{name}"
        ss = r.mapping(ss, key)
        device = r.string(ss, "device", key)
        if device not in DEVICES:
            raise r.fail(f"{key}.device", f"unknown device {device!r} (known: {', '.join(DEVICES)})")
        ss = _merge(r.mapping(defaults.get(device), f"defaults.{device}"), ss)
        if device == "TUeES030":
            slaves.append(_parse_es030(r, str(name), ss, key, targets, em_volts, lines))
        elif device == "EL2008":
            n_bits = r.integer(ss, "bits", key, 8, minimum=1)
            brakes = []
            for bit, tgt in r.mapping(ss.get("brakes"), f"{key}.brakes").items():
                if not isinstance(bit, int) or not 0 <= bit < n_bits:
                    raise r.fail(f"{key}.brakes", f"bit {bit!r} is not in 0..{n_bits - 1}")
                brakes.append((bit, r.target(tgt, f"{key}.brakes.{bit}", targets)))
            slaves.append(EL2008Spec(str(name), n_bits, tuple(sorted(brakes))))
        else:
            servos = ss.get("servos", [])
            if not isinstance(servos, list) or not all(isinstance(s, str) for s in servos):
                raise r.fail(f"{key}.servos", f"expected a list of names, got {servos!r}")
            initial = ss.get("initial", [0.0] * len(servos))
            if not isinstance(initial, list) or len(initial) != len(servos):
                raise r.fail(f"{key}.initial", f"expected {len(servos)} angles, got {initial!r}")
            slaves.append(DynamixelSpec(str(name), tuple(servos),
                                        r.number(ss, "max_speed", key, 1.0, minimum=0.0),
                                        tuple(float(x) for x in initial)))
    if not slaves:
        raise r.fail("slaves", "at least one slave is needed")

    magnitudes = {}
    for kind, v in r.mapping(top.get("fault_magnitudes"), "fault_magnitudes").items():
        magnitudes[str(kind)] = r.number({"v": v}, "v", f"fault_magnitudes.{kind}")

    return BusSpec(path, plants, targets, tuple(slaves), delay_sensors, delay_commands, prob,
                   burst[0], burst[1], watchdog, cuts, tuple(lines), magnitudes)


def _parse_es030(r: _Reader, name: str, ss: dict, key: str, targets: dict,
                 em_volts: tuple[float, float], lines: list[str]) -> ES030Spec:
    converters = {"analogOuts": r.mapping(ss.get("analog_out"), f"{key}.analog_out"),
                  "pwmDutyMotors": r.mapping(ss.get("pwm"), f"{key}.pwm")}
    amp = r.mapping(ss.get("amplifier"), f"{key}.amplifier")
    motor = r.mapping(ss.get("motor"), f"{key}.motor")
    drives = []
    drives_raw = ss.get("drives") or []
    if not isinstance(drives_raw, list):
        raise r.fail(f"{key}.drives", "expected a list")
    for i, d in enumerate(drives_raw):
        dk = f"{key}.drives[{i}]"
        d = r.mapping(d, dk)
        output = r.string(d, "output", dk)
        if output not in converters:
            raise r.fail(f"{dk}.output", f"expected analogOuts or pwmDutyMotors, got {output!r}")
        conv = converters[output]
        ck = f"{key}.{'analog_out' if output == 'analogOuts' else 'pwm'}"
        full_bits = r.number(conv, "full_scale_bits", ck)
        if full_bits == 0:
            raise r.fail(f"{ck}.full_scale_bits", "must not be 0")
        channel = r.integer(d, "channel", dk, minimum=0)
        if channel >= ES030_SIZES[output]:
            raise r.fail(f"{dk}.channel", f"{output} has channels 0..{ES030_SIZES[output] - 1}, got {channel}")
        # per-drive values override the board's amplifier and motor sections
        cfg = {"amplifier_gain": amp.get("gain"), "amplifier_limit": amp.get("limit"),
               "torque_constant": motor.get("torque_constant"), **d}
        volts_per_bit = r.number(conv, "full_scale_volts", ck) / full_bits
        # an amplifier offset may be given in command bits, in volts, or both (summed)
        offset = r.number(cfg, "offset_bits", dk, 0.0) + r.number(cfg, "offset_volts", dk, 0.0) / volts_per_bit
        drives.append(DriveSpec(
            output, channel, r.target(d.get("target"), f"{dk}.target", targets),
            volts_per_bit,
            int(r.number(conv, "clamp_bits", ck, minimum=0)),
            r.number(cfg, "amplifier_gain", dk),
            r.number(cfg, "amplifier_limit", dk, minimum=0),
            r.number(cfg, "torque_constant", dk),
            offset,
            r.number(cfg, "sign", dk, 1.0)))

    enc_cfg = r.mapping(ss.get("encoder"), f"{key}.encoder")
    encoders: list[EncoderSpec | None] = []
    for i, e in enumerate(_channel_list(r, ss, "encoders", key)):
        ek = f"{key}.encoders[{i}]"
        if e is None:
            encoders.append(None)
            continue
        e = {"target": e} if isinstance(e, str) else r.mapping(e, ek)
        cfg = _merge(enc_cfg, e)
        encoders.append(EncoderSpec(r.target(cfg.get("target"), f"{ek}.target", targets),
                                    r.number(cfg, "counts_per_rev", ek, minimum=1e-9),
                                    r.integer(cfg, "bits", ek, 16, minimum=1),
                                    r.number(cfg, "sign", ek, 1.0), r.integer(cfg, "initial", ek, 0)))

    cal_cfg = r.mapping(ss.get("calliper"), f"{key}.calliper")
    caliphers: list[CalliperSpec | None] = []
    for i, c in enumerate(_channel_list(r, ss, "caliphers", key)):
        ck = f"{key}.caliphers[{i}]"
        if c is None:
            caliphers.append(None)
            continue
        tname = r.target(c, ck, targets)
        if targets[tname].calliper is None:
            raise r.fail(ck, f"target {tname} has no calliper index")
        caliphers.append(CalliperSpec(tname, r.string(cal_cfg, "sensor", f"{key}.calliper", "calipers"),
                                      targets[tname].calliper,
                                      r.number(cal_cfg, "resolution", f"{key}.calliper", 1e-5, minimum=1e-12),
                                      r.integer(cal_cfg, "bits", f"{key}.calliper", 16, minimum=1)))

    analog: dict[str, tuple[AnalogInSpec, ...]] = {}
    for port, yaml_key in (("forceSensors", "force_sensors"), ("positionSensors", "position_sensors"),
                           ("analogIns", "analog_ins")):
        chans = []
        for i, a in enumerate(_channel_list(r, ss, yaml_key, key, ES030_SIZES[port])):
            chans.append(_parse_analog(r, a, f"{key}.{yaml_key}[{i}]", targets, em_volts, lines))
        analog[port] = tuple(chans)

    dins = ss.get("digital_ins", [False] * 4)
    if not isinstance(dins, list) or len(dins) > 4 or not all(isinstance(b, bool) for b in dins):
        raise r.fail(f"{key}.digital_ins", f"expected up to 4 booleans, got {dins!r}")
    adc = r.mapping(ss.get("adc"), f"{key}.adc")
    return ES030Spec(name, tuple(drives), tuple(encoders), tuple(caliphers), analog,
                     tuple(dins) + (False,) * (4 - len(dins)),
                     r.number(adc, "full_scale", f"{key}.adc", 3.3, minimum=1e-9),
                     r.integer(adc, "bits", f"{key}.adc", 12, minimum=1),
                     r.number(adc, "noise", f"{key}.adc", 0.0, minimum=0.0),
                     r.number(ss, "current_noise", key, 0.0, minimum=0.0))


def _channel_list(r: _Reader, ss: dict, k: str, key: str, size: int | None = None) -> list:
    size = size or ES030_SIZES[k]
    v = ss.get(k) or []
    if not isinstance(v, list) or len(v) > size:
        raise r.fail(f"{key}.{k}", f"expected a list of at most {size} channels, got {v!r}")
    return list(v) + [None] * (size - len(v))


def _parse_analog(r: _Reader, a: Any, ak: str, targets: dict, em_volts: tuple[float, float],
                  lines: list[str]) -> AnalogInSpec:
    if a is None:
        return AnalogInSpec("none")
    a = r.mapping(a, ak)
    kind = r.string(a, "kind", ak)
    if kind not in ANALOG_KINDS:
        raise r.fail(f"{ak}.kind", f"unknown kind {kind!r} (known: {', '.join(ANALOG_KINDS)})")
    if kind == "none":
        return AnalogInSpec("none")
    if kind == "constant":
        return AnalogInSpec(kind, {"volts": r.number(a, "volts", ak)})
    if kind == "battery":
        return AnalogInSpec(kind, {"volts": r.number(a, "volts", ak, minimum=0),
                                   "divider": r.number(a, "divider", ak, minimum=0)})
    if kind == "thermistor":
        poly = a.get("polynomial", [128.1, -36.73, 1.465])
        if not isinstance(poly, list) or len(poly) != 3:
            raise r.fail(f"{ak}.polynomial", f"expected 3 coefficients, got {poly!r}")
        return AnalogInSpec(kind, {
            "target": r.target(a.get("target"), f"{ak}.target", targets),
            "ambient": r.number(a, "ambient", ak),
            "winding_resistance": r.number(a, "winding_resistance", ak, minimum=0),
            "thermal_resistance": r.number(a, "thermal_resistance", ak, minimum=0),
            "time_constant": r.number(a, "time_constant", ak, minimum=1e-9),
            "polynomial": tuple(float(c) for c in poly)})
    if kind == "emergency":
        line = r.string(a, "line", ak)
        if line in lines:
            raise r.fail(f"{ak}.line", f"emergency line {line} is wired twice")
        lines.append(line)
        return AnalogInSpec(kind, {"line": line, "released_volts": em_volts[0], "pressed_volts": em_volts[1]})
    return AnalogInSpec(kind, {"plant": r.string(a, "plant", ak), "sensor": r.string(a, "sensor", ak),
                               "index": r.integer(a, "index", ak, 0, minimum=0),
                               "volts_per_unit": r.number(a, "volts_per_unit", ak, 1.0),
                               "offset_volts": r.number(a, "offset_volts", ak, 0.0)})
