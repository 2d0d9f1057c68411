"""SERGIOCUSTOM::ConversionSpindleAngle: joint angles <-> spindle lengths."""
import logging
import math
import re

import numpy as np
import pytest

from deployer.core import Activity, Engine, TaskContext, connect
from deployer.core.errors import PropertyTypeError
from deployer.core.msgs import JointState
from deployer.testing import Harness
from sergio.custom.conversion_spindle_angle import ConversionSpindleAngle

NAMES = ["ankle_joint", "knee_joint", "hip_joint"]


def by_hand_lengths(q0: float, q2: float) -> list[float]:
    return [math.sqrt(0.150052 - 0.115090 * math.cos(q0 + 0.614223)),
            math.sqrt(0.174737 - 0.064849 * math.cos(q2 - 0.205912))]


def test_angles_to_spindle_lengths():
    h = Harness(ConversionSpindleAngle)
    assert h.comp.port("in").size == 3 and h.comp.port("out").size == 2
    h.feed("in", np.array([0.5, 1.0, 1.4]))
    h.step()
    np.testing.assert_allclose(h.output("out"), by_hand_lengths(0.5, 1.4), rtol=1e-12)


def test_angle_inputs_are_clamped(caplog):
    h = Harness(ConversionSpindleAngle)
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.feed("in", np.array([-1.0, 0.0, 4.0]))
        h.step()
        h.feed("in", np.array([3.0, 0.0, 0.0]))
        h.step()
    lengths = np.array(h.outputs("out"))
    np.testing.assert_allclose(lengths[0], by_hand_lengths(-0.614223, 3.347504), rtol=1e-12)
    np.testing.assert_allclose(lengths[1], by_hand_lengths(2.527369, 0.205912), rtol=1e-12)
    assert sum("clamped" in r.getMessage() for r in caplog.records) == 1


def test_spindle_lengths_to_angles():
    h = Harness(ConversionSpindleAngle, {"spindle_to_angle": True})
    assert h.comp.port("in").size == 2 and h.comp.port("out").size == 3
    l1, l2 = 0.30, 0.40
    h.feed("in", np.array([l1, l2]))
    h.step()
    q0 = math.acos((l1 ** 2 - 0.150052) / -0.115090) - 0.614223
    q2 = math.acos((l2 ** 2 - 0.174737) / -0.064849) + 0.205912
    x1_sq = 0.171033 - 0.107369 * math.cos(q0 + 0.756629)
    x1 = math.sqrt(x1_sq)
    q1 = 2.913677 - math.acos((-0.133132 - x1_sq) / (-0.779956 * x1)) \
        - math.acos((0.132722 - x1_sq) / (-0.155586 * x1))
    np.testing.assert_allclose(h.output("out"), [q0, q1, q2], rtol=1e-12)


def test_round_trip_through_two_components_over_the_working_range():
    engine = Engine()
    driver = engine.add(TaskContext("driver"))
    engine.set_activity(driver, Activity(0.001))
    to_len = engine.add(ConversionSpindleAngle("to_len"))
    to_ang = engine.add(ConversionSpindleAngle("to_ang"))
    to_ang.spindle_to_angle = True
    assert to_len.configure() and to_ang.configure()
    feed = driver.add_output("q", "doubles", size=3)
    connect(feed, to_len.port("in"))
    connect(to_len.port("out"), to_ang.port("in"))
    assert to_len.start() and to_ang.start()
    for q0 in np.linspace(0.15, 1.0, 7):
        for q2 in np.linspace(1.0, 2.3, 7):
            feed.write(np.array([q0, 0.0, q2]))
            engine.step()  # the event chain runs within the tick
            q = to_ang.port("out").last
            assert q[0] == pytest.approx(q0, abs=1e-9) and q[2] == pytest.approx(q2, abs=1e-9)


def test_joint_states_with_names():
    h = Harness(ConversionSpindleAngle, {"spindle_to_angle": True, "output_joint_states": True,
                                         "JointNames": NAMES})
    h.step(2)
    h.feed("in", np.array([0.30, 0.40]))
    h.step()
    js = h.output("out_joints")
    assert isinstance(js, JointState) and js.name == NAMES
    np.testing.assert_array_equal(js.position, h.output("out"))
    assert js.stamp == pytest.approx(0.002)


def test_out_joints_only_when_asked_and_needs_three_names():
    assert "out_joints" not in Harness(ConversionSpindleAngle).comp.ports
    h = Harness(ConversionSpindleAngle, {"output_joint_states": True, "JointNames": ["a", "b"]})
    assert "out_joints" in h.comp.ports
    assert not h.started
    assert all(w in h.comp.last_error for w in ("uut", "JointNames", "['a', 'b']"))


def test_a_bad_element_makes_the_outputs_that_depend_on_it_nan(caplog):
    """Never silent, and never a valid-looking end position: NaN or inf gives NaN where
    the output depends on it (said once); the other outputs are computed."""
    h = Harness(ConversionSpindleAngle, {"spindle_to_angle": True})
    h.feed("in", np.array([0.30, 0.40]))
    h.step()
    good = h.output("out")
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.feed("in", np.array([math.nan, 0.40]))
        h.step()
        q = h.output("out")
        assert np.isnan(q[:2]).all() and q[2] == good[2]
        h.feed("in", np.array([0.30, math.inf]))
        h.step()
        q = h.output("out")
        assert q[:2].tolist() == good[:2].tolist() and np.isnan(q[2])
    msgs = [r.getMessage() for r in caplog.records]
    assert msgs == ["uut: input in[0] = nan: not a finite number; the outputs that depend on it are NaN "
                    "(reported once until the next start)"]
    h = Harness(ConversionSpindleAngle)  # angles to lengths: q0 -> l1, q2 -> l2
    h.feed("in", np.array([0.5, math.nan, -math.inf]))
    h.step()
    out = h.output("out")
    assert out[0] == pytest.approx(by_hand_lengths(0.5, 1.4)[0], rel=1e-12) and np.isnan(out[1])


def test_sizes_are_data_missing_elements_read_as_zero_extra_ones_are_ignored(caplog):
    h = Harness(ConversionSpindleAngle, {"spindle_to_angle": True})
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.feed("in", np.array([0.30, 0.40, 0.50]))
        h.step()
    expected = h.output("out")
    h2 = Harness(ConversionSpindleAngle, {"spindle_to_angle": True}, name="ref")
    h2.feed("in", np.array([0.30, 0.40]))
    h2.step()
    assert h2.output("out").tolist() == expected.tolist()
    assert any(r.getMessage().startswith("uut: input in received 3 values where 2 are expected")
               for r in caplog.records)


def test_joint_names_are_checked_on_a_write_while_running_and_the_mode_cannot_change():
    h = Harness(ConversionSpindleAngle, {"output_joint_states": True, "JointNames": NAMES})
    with pytest.raises(PropertyTypeError, match=re.escape(
            "uut.JointNames needs 3 names (ankle, knee, hip) for out_joints, got 2: ['a', 'b']: "
            "refused while uut runs")):
        h.comp.property("JointNames").set(["a", "b"])
    assert h.comp.JointNames == NAMES
    with pytest.raises(PropertyTypeError, match="spindle_to_angle cannot change while uut runs"):
        h.comp.property("spindle_to_angle").set(True)


def test_lengths_outside_the_geometry_give_limit_angles():
    h = Harness(ConversionSpindleAngle, {"spindle_to_angle": True})
    h.feed("in", np.array([0.05, 0.9]))
    h.step()
    q = h.output("out")
    assert np.all(np.isfinite(q))
    assert q[0] == pytest.approx(-0.614223) and q[2] == pytest.approx(3.347504)


def test_start_needs_in_connected():
    h = Harness(ConversionSpindleAngle, start=False)
    h.comp.port("in").disconnect()
    assert not h.comp.start()
    assert "uut" in h.comp.last_error and "'in'" in h.comp.last_error
