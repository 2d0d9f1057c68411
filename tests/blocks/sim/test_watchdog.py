"""The boards' process-data watchdog: a long frame loss switches their outputs off."""
from __future__ import annotations

import numpy as np

from deployer.core.msgs import AnalogMsg, DigitalMsg

from simbus_testkit import bus_dict, rig, scripted


def _drive(h):
    h.feed("Slave_1001.enablePort", True)
    h.feed("Slave_1001.analogOuts", AnalogMsg(np.array([200.0, -200.0])))
    h.feed("Slave_1003.bits", DigitalMsg([True, True]))


def _trace(h, n):
    """(wheel torques on, brakes released) per cycle."""
    out = []
    for _ in range(n):
        h.step()
        out.append((bool(np.any(h.comp.sim.plants["base"].torques != 0.0)),
                    not bool(np.all(h.comp.sim.plants["torso"].brakes))))
    return out


def test_a_loss_longer_than_the_watchdog_switches_every_output_off_until_a_frame_arrives(tmp_path, caplog):
    h = rig(tmp_path, bus_dict(base=scripted(), torso=scripted(), watchdog=0.01))
    _drive(h)
    h.comp.operation("injectFault")("frame_loss", "bus", 0.005, 0.020)    # cycles 5..24
    with caplog.at_level("WARNING", logger="deployer"):
        seen = _trace(h, 30)
    # on through the first 10 lost cycles (the last commands), off from the 11th
    # (cycle 15) until the first frame after the loss (cycle 25) brings the commands back
    assert seen == [(True, True)] * 15 + [(False, False)] * 10 + [(True, True)] * 5
    said = [r.getMessage() for r in caplog.records if "watchdog" in r.getMessage()
            or "process data again" in r.getMessage()]
    assert len(said) == 2 and "switched their outputs off" in said[0] and "again after 20 ms" in said[1]


def test_bursts_within_the_watchdog_keep_the_last_commands(tmp_path):
    h = rig(tmp_path, bus_dict(base=scripted(), torso=scripted(), watchdog=0.01))
    _drive(h)
    for start in (0.005, 0.020, 0.035):
        h.comp.operation("injectFault")("frame_loss", "bus", start, 0.010)   # 10 cycles each
    assert _trace(h, 50) == [(True, True)] * 50


def test_without_a_watchdog_the_boards_keep_their_last_commands(tmp_path):
    h = rig(tmp_path, bus_dict(base=scripted(), torso=scripted()))
    _drive(h)
    h.comp.operation("injectFault")("frame_loss", "bus", 0.005, 1.0)
    assert _trace(h, 300) == [(True, True)] * 300
