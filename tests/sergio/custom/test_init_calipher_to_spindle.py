"""SERGIOCUSTOM::InitCalipherToSpindle: callipers -> spindle lengths, encoders initialised once."""
import logging
import math

import numpy as np
import pytest

from deployer.core.errors import PropertyTypeError
from deployer.core.msgs import AnalogMsg, Bool
from deployer.testing import Harness
from sergio.custom.init_calipher_to_spindle import InitCalipherToSpindle

OFFSETS = [-0.22986, -0.22312]  # SERGIO's offset_caliphers, board order (trunk, leg)


def readings(q0: float, q2: float) -> AnalogMsg:
    """What the board reports at (q0, q2): gas-spring length minus offset, wrapped at
    0.65536 m, leg and trunk swapped. Written from the contract's formulas."""
    x_leg = math.sqrt(0.157277 - 0.102398 * math.cos(q0 + 0.756629))
    x_trunk = math.sqrt(0.154980 - 0.060929 * math.cos(q2 - 0.220697))
    return AnalogMsg(values=np.array([(x_trunk - OFFSETS[0]) % 0.65536, (x_leg - OFFSETS[1]) % 0.65536]))


def lengths(q0: float, q2: float) -> list[float]:
    return [math.sqrt(0.150052 - 0.115090 * math.cos(q0 + 0.614223)),
            math.sqrt(0.174737 - 0.064849 * math.cos(q2 - 0.205912))]


def make() -> Harness:
    return Harness(InitCalipherToSpindle, {"offset_caliphers": OFFSETS})


def test_spindle_lengths_from_the_callipers():
    h = make()
    h.feed("in_calipher", readings(0.6, 1.7))
    h.step()
    np.testing.assert_allclose(h.output("out"), lengths(0.6, 1.7), rtol=1e-9)


def test_a_reading_below_a_tenth_of_a_metre_has_wrapped():
    # trunk up at q2 = 2.3 (spindle 0.455 m, inside the limits): its calliper reads
    # x + 0.22986 > 0.65536, so the board shows a few millimetres
    msg = readings(0.6, 2.3)
    assert msg.values[0] < 0.1
    h = make()
    h.feed("in_calipher", msg)
    h.step()
    np.testing.assert_allclose(h.output("out"), lengths(0.6, 2.3), rtol=1e-9)


def test_out_reset_written_once_out_safe_after_it():
    h = make()
    h.feed("in_calipher", AnalogMsg(values=np.zeros(2)))  # the board has not reported yet
    h.step()
    assert h.outputs("out_reset") == [] and h.output("out_safe") == Bool(False)
    for q0 in (0.5, 0.55, 0.6):
        h.feed("in_calipher", readings(q0, 1.7))
        h.step()
    assert len(h.outputs("out_reset")) == 1
    np.testing.assert_allclose(h.outputs("out_reset")[0], lengths(0.5, 1.7), rtol=1e-9)
    assert [b.data for b in h.outputs("out_safe")] == [False, True, True, True]
    assert len(h.outputs("out")) == 3  # the calliper lengths keep coming


def test_a_restart_initialises_again():
    h = make()
    h.feed("in_calipher", readings(0.5, 1.7))
    h.step()
    h.comp.stop()
    assert h.comp.start()
    h.feed("in_calipher", readings(0.7, 1.7))
    h.step()
    assert len(h.outputs("out_reset")) == 2


def test_impossible_readings_do_not_initialise_and_write_nan(caplog):
    """A reading that cannot give the torso's position: NaN on out (never silent), no
    out_reset, out_safe stays false. A missing reading is not read as 0 here."""
    h = make()
    with caplog.at_level(logging.WARNING, logger="deployer"):
        for values in ([0.3, 0.5], [0.3, 0.5], [math.nan, 0.5], [0.5]):
            h.feed("in_calipher", AnalogMsg(values=np.array(values)))
            h.step()
        h.feed("in_calipher", 0.5)  # not an AnalogMsg
        h.step()
    assert h.outputs("out_reset") == []
    assert len(h.outputs("out")) == 5 and all(np.isnan(o).all() and len(o) == 2 for o in h.outputs("out"))
    assert all(not b.data for b in h.outputs("out_safe"))
    msgs = [r.getMessage() for r in caplog.records]
    assert len(msgs) == 3 and all("uut" in m and "not initialised" in m for m in msgs)
    assert "in_calipher carries [nan, 0.5], expected 2 finite readings" in msgs[1]
    assert "in_calipher received a float, not an AnalogMsg" in msgs[2]
    h.feed("in_calipher", readings(0.5, 1.7))  # a good reading still initialises
    h.step()
    assert len(h.outputs("out_reset")) == 1 and h.output("out_safe") == Bool(True)


def test_extra_readings_are_ignored_said_once(caplog):
    h = make()
    msg = readings(0.6, 1.7)
    h.feed("in_calipher", AnalogMsg(values=np.append(msg.values, 0.3)))
    h.step()
    np.testing.assert_allclose(h.output("out"), lengths(0.6, 1.7), rtol=1e-9)
    assert any(r.getMessage().startswith("uut: input in_calipher.values received 3 values where 2 are "
                                         "expected: the extra elements are ignored") for r in caplog.records)


def test_a_bad_offset_written_while_running_is_refused_and_the_old_one_kept():
    h = make()
    for bad, words in (([0.1], "offset_caliphers needs 2 offsets (trunk, leg) in m, got 1: [0.1]"),
                       ([math.nan, 0.1], "offset_caliphers[0] = nan is not a finite number")):
        with pytest.raises(PropertyTypeError) as exc:
            h.comp.property("offset_caliphers").set(bad)
        assert words in str(exc.value) and "refused while uut runs; it stays [-0.22986, -0.22312]" in str(exc.value)
    h.feed("in_calipher", readings(0.6, 1.7))
    h.step()
    np.testing.assert_allclose(h.output("out"), lengths(0.6, 1.7), rtol=1e-9)


def test_bad_offsets_and_missing_input_refuse_start():
    h = Harness(InitCalipherToSpindle, {"offset_caliphers": [-0.2]})
    assert not h.started
    assert all(w in h.comp.last_error for w in ("uut", "offset_caliphers", "[-0.2]"))
    h = Harness(InitCalipherToSpindle, start=False)
    h.comp.in_calipher.disconnect()
    assert not h.comp.start() and "in_calipher" in h.comp.last_error
