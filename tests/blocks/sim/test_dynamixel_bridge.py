"""The Dynamixel bridge stand-in: servos moving at a limited speed to their goals."""
from __future__ import annotations

import numpy as np
import pytest

from deployer.core.msgs import AnalogMsg

from simbus_testkit import bus_dict, rig


def test_servos_move_to_their_goals_at_max_speed_only_with_torque_on(tmp_path):
    h = rig(tmp_path, bus_dict())
    h.feed("Slave_1004.goalPositions", AnalogMsg(np.array([0.5, -0.1])))
    h.step(10)
    assert h.output("Slave_1004.presentPositions").values.tolist() == [0.0, 0.0]
    h.feed("Slave_1004.torqueEnable", True)
    h.step(201)  # the sample of cycle k shows k cycles of motion
    pos = h.output("Slave_1004.presentPositions").values.tolist()
    assert pos == pytest.approx([0.2, -0.1])  # 1 rad/s for 0.2 s; the second one arrived
    assert h.output("Slave_1004.moving").values == [True, False]
    h.step(400)
    assert h.output("Slave_1004.presentPositions").values.tolist() == pytest.approx([0.5, -0.1])
    assert h.output("Slave_1004.moving").values == [False, False]
