"""sergio.testing.strategies: each strategy draws what its docstring promises."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings, strategies as st
from budget import examples

from sergio.testing.strategies import (DASHBOARD_CODES, SERGIO_BASE_FAULTS, SERGIO_FAULTS, WILD_VALUES,
                                       dashboard_sequences, emergency_sequences, fault_schedules,
                                       frame_loss_bursts, frame_loss_schedules, joint_state_streams,
                                       signal_streams, signal_values, signal_vectors, twist_streams)
from deployer.core.msgs import JointState, Twist

FAST = settings(max_examples=examples(30), deadline=None)


@FAST
@given(v=signal_vectors(4, bound=2.0))
def test_signal_vectors_have_the_size_and_only_finite_bounded_or_wild_values(v):
    assert isinstance(v, np.ndarray) and v.shape == (4,)
    assert all((math.isfinite(x) and abs(x) <= 2.0) or x in WILD_VALUES or math.isnan(x) for x in v)


@FAST
@given(v=signal_vectors(3, bound=1.0, nan=False, inf=False, huge=False))
def test_signal_vectors_can_be_tame(v):
    assert np.all(np.isfinite(v)) and np.all(np.abs(v) <= 1.0)


def test_wild_values_appear_at_about_the_asked_share():
    seen = []

    @settings(max_examples=examples(200), deadline=None, database=None, derandomize=True)
    @given(x=signal_values(bound=1.0, wild_weight=0.3))
    def draw(x):
        seen.append(x)
    draw()
    wild = sum(not (math.isfinite(x) and abs(x) <= 1.0) for x in seen)
    assert 0 < wild < len(seen)


@FAST
@given(s=signal_streams(2, length=(5, 50), bound=3.0, wild=False))
def test_signal_streams_are_n_by_size_and_bounded_without_wild(s):
    assert s.ndim == 2 and s.shape[1] == 2 and 5 <= s.shape[0] <= 50
    assert np.all(np.isfinite(s)) and np.all(np.abs(s) <= 3.0 + 1e-12)


@FAST
@given(stream=twist_streams(duration=1.0, period=0.01, start=0.5))
def test_twist_streams_are_sorted_twists_inside_the_window(stream):
    times = [t for t, _ in stream]
    assert times == sorted(times)
    assert all(0.5 - 1e-9 <= t < 1.5 + 1e-9 for t in times)
    assert all(isinstance(m, Twist) for _, m in stream)


def test_twist_streams_can_hold_gaps_bursts_out_of_range_and_nan():
    found = {"gap": False, "burst": False, "far": False, "nan": False}

    @settings(max_examples=examples(40), deadline=None, database=None, derandomize=True)
    @given(stream=twist_streams(max_vel=(1.0, 1.0, 1.0), duration=2.0, period=0.01, max_gap=1.0))
    def draw(stream):
        times = np.array([t for t, _ in stream])
        if times.size > 1:
            found["gap"] |= bool(np.any(np.diff(times) > 0.5))
            found["burst"] |= bool(np.any(np.diff(times) == 0))
        for _, m in stream:
            v = [m.linear.x, m.linear.y, m.angular.z]
            found["nan"] |= not all(math.isfinite(x) for x in v)
            found["far"] |= any(math.isfinite(x) and abs(x) > 1.0 for x in v)
    draw()
    assert all(found.values()), found


@FAST
@given(stream=joint_state_streams(["legs", "trunk"], max_position=[0.394, 0.456], min_position=[0.259, 0.360],
                                  out_of_range=False, wild=False, duration=0.5))
def test_joint_state_streams_stay_in_range_when_asked(stream):
    for _, m in stream:
        assert isinstance(m, JointState) and m.name == ["legs", "trunk"]
        assert np.all(m.position >= np.array([0.259, 0.360]) - 1e-12)
        assert np.all(m.position <= np.array([0.394, 0.456]) + 1e-12)


@FAST
@given(faults=fault_schedules(SERGIO_BASE_FAULTS, horizon=(0.1, 0.9), max_faults=4, max_duration=0.2))
def test_fault_schedules_draw_valid_kinds_targets_and_tick_aligned_windows(faults):
    assert len(faults) <= 4
    for f in faults:
        assert f.target in SERGIO_BASE_FAULTS[f.kind]
        assert 0.1 - 1e-3 <= f.start <= 0.9 + 1e-3 and 0.001 - 1e-12 <= f.duration <= 0.2 + 1e-3
        assert abs(f.start * 1000 - round(f.start * 1000)) < 1e-6


def test_the_base_fault_table_has_no_torso_targets():
    assert all(t not in ("legs", "trunk") for ts in SERGIO_BASE_FAULTS.values() for t in ts)
    assert set(SERGIO_BASE_FAULTS) < set(SERGIO_FAULTS)


@FAST
@given(f=frame_loss_bursts(max_frames=3), bursts=frame_loss_schedules(max_frames=3, min_gap=5, start=0.2))
def test_frame_loss_bursts_never_merge_into_longer_ones(f, bursts):
    assert f.kind == "frame_loss" and 1 <= round(f.duration * 1000) <= 3
    ends = [(round(b.start * 1000), round((b.start + b.duration) * 1000)) for b in bursts]
    assert all(1 <= e - s <= 3 for s, e in ends)
    assert all(s2 - e1 >= 5 for (_, e1), (s2, _) in zip(ends, ends[1:]))
    assert ends[0][0] >= 200


@FAST
@given(seq=dashboard_sequences(parts=(1, 2), horizon=(0.0, 1.0), junk=False),
       presses=emergency_sequences(horizon=(0.0, 1.0)))
def test_operator_sequences_are_sorted_and_well_formed(seq, presses):
    assert [t for t, _ in seq] == sorted(t for t, _ in seq)
    for _, cmd in seq:
        assert cmd.shape == (2,) and cmd[0] in (0, 1, 2) and cmd[1] in DASHBOARD_CODES
    assert [p[1] for p in presses] == sorted(p[1] for p in presses)
    assert all(line.startswith("ebutton") and hold > 0 for line, _, hold in presses)
