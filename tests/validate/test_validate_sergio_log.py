"""Reading deployer logs for the SERGIO modes: columns, NaN rows, the actuator chain, held frames."""

import numpy as np
import pytest

from analysis.errors import InputError
from sergio.diagnose.log import (actuators, frame_loss_finding, held_rows, is_bus_rate, read_log,
                                 signal)


def write(path, header, rows):
    path.write_text(",".join(header) + "\n" + "\n".join(",".join(str(v) for v in r) for r in rows) + "\n")
    return path


def test_leading_nan_rows_of_the_recorder_are_dropped(tmp_path):
    path = write(tmp_path / "log.csv", ["time", "A.out[0]", "B.out[0]"],
                 [[0.0, 1.0, "nan"], [0.001, 1.0, "nan"], [0.002, 1.0, 2.0], [0.003, 1.5, 2.5]])
    log = read_log(path)
    assert log.t.tolist() == [0.002, 0.003]
    assert log.first_line == 4


def test_nan_after_the_start_names_the_line_and_column(tmp_path):
    path = write(tmp_path / "log.csv", ["time", "A.out[0]"], [[0.0, 1.0], [0.001, "nan"], [0.002, 1.0]])
    with pytest.raises(InputError, match=r"line 3: column 'A.out\[0\]' is not a finite number"):
        read_log(path)


def test_time_must_increase_and_exist(tmp_path):
    path = write(tmp_path / "log.csv", ["time", "A.out[0]"], [[0.0, 1.0], [0.002, 1.0], [0.001, 1.0]])
    with pytest.raises(InputError, match=r"line 4: time column 'time' is not increasing"):
        read_log(path)
    path = write(tmp_path / "notime.csv", ["t", "A.out[0]"], [[0.0, 1.0], [0.1, 1.0]])
    with pytest.raises(InputError, match="no column 'time'"):
        read_log(path)
    with pytest.raises(InputError, match="cannot read"):
        read_log(tmp_path / "missing.csv")


def test_missing_signal_columns_are_named(tmp_path):
    path = write(tmp_path / "log.csv", ["time", "OutputLimit.out[0]"], [[0.0, 1.0], [0.1, 1.0]])
    log = read_log(path)
    with pytest.raises(InputError) as info:
        signal(log, ("OutputLimit.out", "Soem.Slave_1003.pwmDutyMotors.values"), 2, "the commands")
    message = str(info.value)
    assert "OutputLimit.out[0..1]" in message and "pwmDutyMotors.values[0..1]" in message
    assert "found only OutputLimit.out[0]" in message


def test_actuator_chain_from_the_bus_description():
    torso = actuators(("legs", "trunk"))
    # PWM: -5 V per 1023 bits (inverted), 10 A/V, 0.0292 Nm/A
    assert torso.nm_per_bit == pytest.approx([-5 / 1023 * 10 * 0.0292] * 2)
    assert torso.torque(np.array([[100.0, 2000.0]]))[0] == pytest.approx(
        [-100 * 5 / 1023 * 0.292, -1000 * 5 / 1023 * 0.292])       # clamped at 1000 bits
    base = actuators(("wheel1", "wheel2", "wheel3", "wheel4"))
    assert base.offset_bits.tolist() == [18.0, 14.0, 8.0, 8.0]
    # the script's compensation cancels the amplifiers' offsets
    assert base.torque(np.array([[-18.0, -14.0, -8.0, -8.0]]))[0] == pytest.approx(np.zeros(4))
    # logged at k, read at k+1, acting over one cycle; encoders one cycle late
    assert base.delay_cycles == 2.5


def test_held_rows_are_lost_frames_only_while_moving(tmp_path):
    t = np.arange(2000) * 0.001
    counts = 4e-7
    # accelerating from rest (single counts at first, as every real start), then 10 counts/ms
    travel = np.where(t < 0.1, 0.02 * t ** 2, 0.004 * (t - 0.05))
    pos = np.column_stack([np.floor(travel / counts) * counts, np.zeros_like(t)])
    pos[2000 // 2:, 0] = pos[1000, 0]           # standing still from 1 s: repeats are normal
    for start, length in ((200, 3), (600, 1)):
        pos[start:start + length] = pos[start - 1]
    rows = [[f"{a:.4f}", repr(float(b)), repr(float(c))] for a, b, c in zip(t, pos[:, 0], pos[:, 1])]
    log = read_log(write(tmp_path / "log.csv", ["time", "E.out[0]", "E.out[1]"], rows))
    assert is_bus_rate(log)
    held = held_rows(log, signal(log, ("E.out",), 2, "positions")[1])
    assert held.bursts == [(0.2, 3), (0.6, 1)]
    finding = frame_loss_finding(held, 1e-5, 2.5, 1e-3)
    assert finding["cause"] == "frame_loss"
    assert finding["parameters"]["lost_frames"] == 4 and finding["parameters"]["longest_burst"] == 3
    # as often as the nominal bus loses frames: no finding
    assert frame_loss_finding(held, 1e-3, 2.5, 1e-3) is None
