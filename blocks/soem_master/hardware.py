"""The real-hardware path of the SOEM master, through ``pysoem`` (optional, untested here).

Used only when ``pysoem`` is installed AND the interface exists AND slaves answer;
otherwise ``open_hardware`` returns None with the reason, and the simulated bus stands
in. The process-data layouts below are assumptions modelled on the TU/e drivers
(``soem_beckhoff_drivers`` / the TUeES030 firmware) and must be checked against the
real firmware before the robot is driven with them; unknown devices get a service
without ports.
"""
from __future__ import annotations

import importlib
import importlib.util
import logging
import struct
from pathlib import Path
from typing import Any

from deployer.core.msgs import AnalogMsg, DigitalMsg, EncoderMsg

log = logging.getLogger("deployer")

# TUeES030 PDOs (assumed, little endian): inputs mstate1 u8, mstate2 u8, encoder 3 x u16,
# current 3 x u16, caliper 2 x u16, force 3 x u16, position 3 x u16, analog 2 x u16,
# digital port u8, time stamp u16; outputs mcom u8, digital port u8, pwm 3 x i16,
# feedforward 3 x i16, analog out 2 x i16.
_ES030_IN = struct.Struct("<BB3H3H2H3H3H2HBH")
_ES030_OUT = struct.Struct("<BB3h3h2h")
_ADC = 3.3 / 4095.0
_CURRENT_PER_BIT = 1e-3   # [A/bit] assumed
_CALLIPER_PER_BIT = 1e-5  # [m/bit], 0.01 mm (tue-interfaces.md)
_RECEIVE_TIMEOUT_US = 2000  # SOEM's EC_TIMEOUTRET


class _ES030Codec:
    """Ports of one TUeES030 and their packing into its process data."""

    def __init__(self, service: Any) -> None:
        out = service.add_output
        self.enc = [out(f"encoder{i + 1}", "EncoderMsg") for i in range(3)]
        self.dins, self.cur, self.cal = out("digitalIns", "DigitalMsg"), out("currents", "AnalogMsg"), out("caliphers", "AnalogMsg")
        self.force, self.pos, self.ain = out("forceSensors", "AnalogMsg"), out("positionSensors", "AnalogMsg"), out("analogIns", "AnalogMsg")
        self.stamp = out("timeStamp", "EncoderMsg")
        self.douts = service.add_input("digitalOuts", "DigitalMsg")
        self.pwm = service.add_input("pwmDutyMotors", "AnalogMsg")
        self.aout = service.add_input("analogOuts", "AnalogMsg")
        self.enable = service.add_input("enablePort", "bool")

    def update(self, slave: Any) -> None:
        v = _ES030_IN.unpack_from(bytes(slave.input))
        enc, cur, cal, force, pos, ain = v[2:5], v[5:8], v[8:10], v[10:13], v[13:16], v[16:18]
        for port, value in zip(self.enc, enc):
            port.write(EncoderMsg(value))
        self.dins.write(DigitalMsg([bool(v[18] >> i & 1) for i in range(4)]))
        self.cur.write(AnalogMsg([c * _CURRENT_PER_BIT for c in cur]))
        self.cal.write(AnalogMsg([c * _CALLIPER_PER_BIT for c in cal]))
        self.force.write(AnalogMsg([c * _ADC for c in force]))
        self.pos.write(AnalogMsg([c * _ADC for c in pos]))
        self.ain.write(AnalogMsg([c * _ADC for c in ain]))
        self.stamp.write(EncoderMsg(v[19]))

        def latest(port: Any, default: Any) -> Any:
            status, sample = port.read()
            return default if sample is None else sample
        enable = bool(latest(self.enable, False))
        pwm = [int(max(-1000, min(1000, round(x)))) for x in list(latest(self.pwm, AnalogMsg()).values)[:3]]
        aout = [int(max(-2000, min(2000, round(x)))) for x in list(latest(self.aout, AnalogMsg()).values)[:2]]
        pwm += [0] * (3 - len(pwm))
        aout += [0] * (2 - len(aout))
        bits = list(latest(self.douts, DigitalMsg()).values)[:4]
        port = sum(1 << i for i, b in enumerate(bits) if b)
        if not enable:
            pwm, aout, port = [0, 0, 0], [0, 0], 0
        slave.output = _ES030_OUT.pack(1 if enable else 0, port, *pwm, 0, 0, 0, *aout)


class _EL2008Codec:
    """An 8-bit digital output terminal: input port ``bits``."""

    def __init__(self, service: Any) -> None:
        self.bits = service.add_input("bits", "DigitalMsg")

    def update(self, slave: Any) -> None:
        status, msg = self.bits.read()
        vals = list(msg.values)[:8] if msg is not None else []
        slave.output = bytes([sum(1 << i for i, b in enumerate(vals) if b)])


class _NoCodec:
    """A device without a known layout: a service without ports."""

    def __init__(self, service: Any) -> None:
        pass

    def update(self, slave: Any) -> None:
        pass


_CODECS = {"TUeES030": _ES030Codec, "EL2008": _EL2008Codec}


class HardwareBus:
    """A real EtherCAT bus through pysoem: receive; if that fails, skip every slave; send."""

    def __init__(self, master: Any, ifname: str) -> None:
        self.master = master
        self.ifname = ifname
        self.codecs: list[tuple[Any, Any]] = []
        self.frames_lost = 0

    def slave_names(self) -> list[str]:
        """``Slave_<hex station address>`` of every slave, in bus order (first Slave_1001)."""
        return [f"Slave_{0x1001 + i:x}" for i in range(len(self.master.slaves))]

    def bind(self, owner: Any) -> None:
        """One service per slave, with the ports of its device's codec."""
        for name, slave in zip(self.slave_names(), self.master.slaves):
            device = str(getattr(slave, "name", ""))
            codec = next((c for key, c in _CODECS.items() if key in device), _NoCodec)
            if codec is _NoCodec:
                log.warning("%s: slave %s (%s) has no known process-data layout: no ports", owner.name, name, device)
            self.codecs.append((codec(owner.provides(name)), slave))

    def cycle(self, t: float, dt: float) -> None:
        """One SOEM cycle, as the TU/e master's updateHook: no working-counter check, no retry."""
        if self.master.receive_processdata(_RECEIVE_TIMEOUT_US) > 0:
            for codec, slave in self.codecs:
                codec.update(slave)
        else:
            self.frames_lost += 1
        self.master.send_processdata()

    def close(self) -> None:
        """Back to INIT and close the socket."""
        try:
            pysoem = importlib.import_module("pysoem")
            self.master.state = pysoem.INIT_STATE
            self.master.write_state()
        finally:
            self.master.close()


def pysoem_installed() -> bool:
    """True when the pysoem package can be imported (it is not imported here)."""
    return importlib.util.find_spec("pysoem") is not None


def open_hardware(ifname: str) -> tuple[HardwareBus | None, str]:
    """A HardwareBus on ``ifname``, or None and the reason no real master could open it."""
    if not pysoem_installed():
        return None, "pysoem is not installed"
    if not Path("/sys/class/net", ifname).exists():
        return None, f"interface {ifname} does not exist"
    pysoem = importlib.import_module("pysoem")
    master = pysoem.Master()
    try:
        master.open(ifname)
    except Exception as exc:  # no permission, interface down: the simulation stands in
        return None, f"cannot open {ifname}: {exc}"
    try:
        if master.config_init() <= 0:
            master.close()
            return None, f"no EtherCAT slave answers on {ifname}"
        master.config_map()
        master.state = pysoem.OP_STATE
        master.write_state()
        master.send_processdata()
    except Exception as exc:  # a bus that does not come up is no bus: say why, simulate
        master.close()
        return None, f"the EtherCAT bus on {ifname} did not start: {exc}"
    return HardwareBus(master, ifname), ""
