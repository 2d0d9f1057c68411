"""The TUeES030 I/O board: encoders, callipers, ADCs in; analog/PWM drives and digital out.

Ports (tue-interfaces.md, "SOEM"). Outputs: ``encoder1..3`` (EncoderMsg, 16-bit
counters), ``digitalIns`` (4), ``currents`` [A], ``caliphers`` [m], ``forceSensors``,
``positionSensors``, ``analogIns`` [V, 12-bit of 3.3 V], ``timeStamp`` (EncoderMsg,
board milliseconds modulo 65536). Inputs: ``digitalOuts``, ``pwmDutyMotors`` [bits,
+-1000], ``analogOuts`` [bits, +-2000], ``enablePort`` (bool). While enable is false
(or was never received) every board output is zero, so the amplifiers give no current.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from deployer.core.msgs import AnalogMsg, DigitalMsg, EncoderMsg

from .conversions import (adc_volts, calliper_reading, command_bits, encoder_count,
                          thermistor_volts, wrap_counter)
from .faults import FaultState
from .slave import Actuation, SampleContext, SimSlave, message_values, read_latest
from .spec import ES030_SIZES, ES030Spec, TargetSpec

_ANALOG_PORTS = ("forceSensors", "positionSensors", "analogIns")


class TUeES030(SimSlave):
    """A simulated TUeES030 board wired to plant motors and sensors by its spec."""

    n_noise = ES030_SIZES["currents"] + sum(ES030_SIZES[p] for p in _ANALOG_PORTS)

    def __init__(self, spec: ES030Spec, targets: dict[str, TargetSpec]) -> None:
        super().__init__(spec.name)
        self.spec = spec
        self.targets = targets
        self._enc_counter = [0] * len(spec.encoders)
        self._enc_last: list[int | None] = [None] * len(spec.encoders)
        self.channel_currents = [0.0] * ES030_SIZES["currents"]
        self.digital_outs = (False,) * ES030_SIZES["digitalOuts"]  # as the board drives them
        # thermistors: (port, channel) -> motor temperature [degC]
        self.temperatures: dict[tuple[str, int], float] = {
            (port, i): a.params["ambient"]
            for port in _ANALOG_PORTS for i, a in enumerate(spec.analog[port]) if a.kind == "thermistor"}
        self._clamps = {out: {d.channel: d.clamp_bits for d in spec.drives if d.output == out}
                        for out in ("analogOuts", "pwmDutyMotors")}
        self._wiring()

    # -- ports ---------------------------------------------------------------------------
    def bind(self, service: Any) -> None:
        super().bind(service)
        out = service.add_output
        self.out_ports = [out(f"encoder{i + 1}", "EncoderMsg", doc="16-bit encoder counter [counts], wraps")
                          for i in range(ES030_SIZES["encoders"])]
        self.out_ports += [
            out("digitalIns", "DigitalMsg", doc="4 digital inputs"),
            out("currents", "AnalogMsg", doc="measured amplifier currents [A], per motor channel"),
            out("caliphers", "AnalogMsg", doc="2 calliper readings [m], 0.01 mm, wrap at 0.65536 m"),
            out("forceSensors", "AnalogMsg", doc="3 ADC channels [V], raw/4095*3.3"),
            out("positionSensors", "AnalogMsg", doc="3 ADC channels [V], raw/4095*3.3"),
            out("analogIns", "AnalogMsg", doc="2 ADC channels [V], raw/4095*3.3"),
        ]
        self.time_port = out("timeStamp", "EncoderMsg", doc="board time [ms] modulo 65536 (heartbeat)")
        self.out_ports.append(self.time_port)
        self.in_digital = service.add_input("digitalOuts", "DigitalMsg", doc="4 digital outputs")
        self.in_pwm = service.add_input("pwmDutyMotors", "AnalogMsg", doc="3 PWM duties [bits], +-1000")
        self.in_analog = service.add_input("analogOuts", "AnalogMsg", doc="2 analog outputs [bits], +-2000 (+-5 V at +-2046)")
        self.in_enable = service.add_input("enablePort", "bool", doc="enable the board outputs")

    # -- sensing ---------------------------------------------------------------------------
    def _wiring(self) -> None:
        # flattened once: the per-cycle loop touches only wired channels and plain floats
        spec = self.spec
        self._enc = []
        for ch, e in enumerate(spec.encoders):
            if e is not None:
                tgt = self.targets[e.target]
                self._enc.append((ch, e, tgt.plant, tgt.motor))
        self._cal = [(i, c, self.targets[c.target].plant) for i, c in enumerate(spec.caliphers) if c is not None]
        # analog channels: (flat index, port, channel, kind, params, volts); the volts of
        # constant and battery channels are the same every cycle, computed here
        self._analog = []
        flat = 0
        for port in _ANALOG_PORTS:
            for i, a in enumerate(spec.analog[port]):
                if a.kind != "none":
                    volts = None
                    if a.kind == "constant":
                        volts = a.params["volts"]
                    elif a.kind == "battery":
                        volts = a.params["volts"] * a.params["divider"]
                    self._analog.append((flat, port, i, a.kind, a.params, volts))
                flat += 1
        self._n_analog = flat
        self._analog_slices = []
        k = 0
        for port in _ANALOG_PORTS:
            self._analog_slices.append((k, k + ES030_SIZES[port]))
            k += ES030_SIZES[port]
        self._drives = [(d, self.targets[d.target]) for d in spec.drives]
        self._n_currents = ES030_SIZES["currents"]
        self._n_douts = ES030_SIZES["digitalOuts"]
        self._max_values = {out: ES030_SIZES[out] for out in ("analogOuts", "pwmDutyMotors")}
        # per drive: its command port and channel, and the clamp of that channel
        self._drive_commands = [(d.output, d.channel, self._clamps[d.output][d.channel]) for d in spec.drives]
        # thermistors: (key in temperatures, target, ambient, R_th * R_w, time constant)
        self._thermistors = []
        for key in self.temperatures:
            tp = spec.analog[key[0]][key[1]].params
            self._thermistors.append((key, tp["target"], tp["ambient"],
                                      tp["thermal_resistance"] * tp["winding_resistance"], tp["time_constant"]))
        self._decay: dict[float, list[float]] = {}  # dt -> 1 - exp(-dt / tau) per thermistor

    def sample(self, ctx: SampleContext, fs: FaultState, noise: list[float]) -> tuple:
        spec, name = self.spec, self.name
        counts = [0] * len(spec.encoders)
        faulty = fs.any
        angles = ctx.angles
        for ch, e, plant, motor in self._enc:
            true = encoder_count(angles[plant][motor], e.counts_per_rev, e.sign)
            last = self._enc_last[ch]
            if last is not None and not (faulty and fs.has("encoder_freeze", e.target, name)):
                self._enc_counter[ch] += true - last
            self._enc_last[ch] = true
            jump = fs.get("encoder_jump", e.target, name) if faulty else None
            count = e.initial + self._enc_counter[ch] + (int(round(jump)) if jump else 0)
            counts[ch] = wrap_counter(count, e.bits)
        msgs: list[Any] = [EncoderMsg(c) for c in counts]
        msgs.append(DigitalMsg(list(spec.digital_ins)))

        n_cur = self._n_currents
        cn = spec.current_noise
        msgs.append(AnalogMsg(np.array([c + cn * z for c, z in zip(self.channel_currents, noise)])))

        cal = [0.0] * len(spec.caliphers)
        for i, c, plant in self._cal:
            length = float(ctx.sensor(plant, c.sensor)[c.index])
            wrong = fs.get("calliper_wrong", c.target) if faulty else None
            cal[i] = calliper_reading(length + (wrong or 0.0), c.resolution, c.bits)
        msgs.append(AnalogMsg(np.array(cal)))

        volts = [0.0] * self._n_analog
        an, fsc, bits = spec.adc_noise, spec.adc_full_scale, spec.adc_bits
        for flat, port, i, kind, params, v in self._analog:
            if v is None:
                v = self._volts(port, i, kind, params, ctx, fs)
            volts[flat] = adc_volts(v + an * noise[n_cur + flat], fsc, bits)
        # one array, one view per port: a sample is never changed after it is written
        board = np.array(volts)
        for a, b in self._analog_slices:
            msgs.append(AnalogMsg(board[a:b]))
        msgs.append(EncoderMsg(wrap_counter(int(round(ctx.t * 1000.0)), 16)))
        return tuple(msgs)

    def _volts(self, port: str, i: int, kind: str, p: dict, ctx: SampleContext, fs: FaultState) -> float:
        if kind == "constant":
            return p["volts"]
        if kind == "battery":
            return p["volts"] * p["divider"]
        if kind == "thermistor":
            return thermistor_volts(self.temperatures[(port, i)], p["polynomial"])
        if kind == "emergency":
            pressed = fs.any and fs.has("emergency_pressed", p["line"])
            return p["pressed_volts"] if pressed else p["released_volts"]
        value = float(ctx.sensor(p["plant"], p["sensor"])[p["index"]])
        return value * p["volts_per_unit"] + p["offset_volts"]

    def write(self, snapshot: tuple, fs: FaultState) -> None:
        # the time stamp is the last port and the last message: a lost heartbeat skips it
        skip_time = fs.any and fs.has("heartbeat_loss", self.name, "bus")
        for port, msg in zip(self.out_ports[:-1] if skip_time else self.out_ports, snapshot):
            port.write(msg)

    # -- commanding ------------------------------------------------------------------------
    def initial_record(self) -> tuple:
        return (False, tuple(0 for _ in self.spec.drives), (False,) * ES030_SIZES["digitalOuts"])

    def _command_values(self, port: Any, out: str) -> list[float] | None:
        """The values of command port ``out`` as floats; None when it never received a
        sample, drives no channel, or its sample is not numbers (its channels give 0)."""
        msg = read_latest(port)
        if msg is None or not self._clamps[out]:
            return None
        values = getattr(msg, "values", None)
        try:
            # tolist: the same floats as float() of each entry, without numpy scalars
            vals = [float(v) for v in (values.tolist() if isinstance(values, np.ndarray) else values)]
        except (TypeError, ValueError):
            self.complain_once(f"{out}:type", f"{out}: cannot read {type(values).__name__} as numbers; "
                                              "its channels are held at 0")
            return None
        if len(vals) > self._max_values[out]:
            self.complain_once(f"{out}:size", f"{out}: {len(vals)} values for {ES030_SIZES[out]} "
                                              "channels; the extra ones are ignored")
        if not all(map(math.isfinite, vals)):
            self.complain_once(f"{out}:nan", f"{out}: non-finite command {vals}; such channels output 0")
        return vals

    def read(self) -> tuple:
        en = read_latest(self.in_enable)
        enable = bool(en) if isinstance(en, (bool, np.bool_)) else False
        values = {"analogOuts": self._command_values(self.in_analog, "analogOuts"),
                  "pwmDutyMotors": self._command_values(self.in_pwm, "pwmDutyMotors")}
        bits = []
        for out, ch, clamp in self._drive_commands:
            vals = values[out]
            bits.append(command_bits(vals[ch], clamp) if vals is not None and ch < len(vals) else 0)
        dmsg = read_latest(self.in_digital)
        dvals = message_values(dmsg)
        n = self._n_douts
        douts = tuple([bool(dvals[i]) if i < len(dvals) else False for i in range(n)])
        return (enable, tuple(bits), douts)

    def apply(self, record: tuple, fs: FaultState, act: Actuation) -> None:
        enable, drive_bits, douts = record
        on = enable and not act.power_cut
        self.digital_outs = douts if on else (False,) * len(douts)
        currents = [0.0] * self._n_currents
        faulty = fs.any
        for (d, tgt), b in zip(self._drives, drive_bits):
            if not on or (faulty and fs.has("motor_disconnected", d.target)):
                current = 0.0
            else:
                extra = fs.get("amplifier_offset", d.target) if faulty else None
                volts = (b + d.offset_bits + (extra or 0.0)) * d.volts_per_bit
                # min(limit, max(-limit, i)) as conditionals (the builtins' choice on ties and NaN)
                i, limit = d.amp_gain * volts, d.amp_limit
                i = i if i > -limit else -limit
                current = i if i < limit else limit
            act.torques[tgt.plant][tgt.motor] += d.sign * d.torque_constant * current
            act.currents[d.target] = current
            currents[d.channel] += current
        self.channel_currents = currents

    def advance(self, dt: float, act: Actuation) -> None:
        # first-order winding temperature: tau dT/dt = T_amb + R_th R i^2 - T, exact step
        decay = self._decay.get(dt)
        if decay is None:
            decay = self._decay[dt] = [1.0 - math.exp(-dt / tc) for *_, tc in self._thermistors]
        for (key, target, ambient, r_th_r, _), k in zip(self._thermistors, decay):
            current = act.currents.get(target, 0.0)
            steady = ambient + r_th_r * current * current
            temp = self.temperatures[key]
            self.temperatures[key] = temp + (steady - temp) * k
