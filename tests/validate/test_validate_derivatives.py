"""States from quantised positions: accuracy, segments at time gaps, standstill deadband."""

import numpy as np

from validate.data import AxisData
from validate.derivatives import estimate_states, split_segments
from validate.synthetic import QUANTUM, generate, trajectory, BASE


def test_derivatives_of_quantised_position_are_accurate():
    data = generate(BASE, seed=4)
    states = estimate_states(data)
    q, qd, qdd = trajectory(data.t, seed=4)
    v = states.valid
    assert np.std((states.q - q)[v]) < QUANTUM
    assert np.std((states.qd - qd)[v]) < 0.01 * np.std(qd)
    assert np.std((states.qdd - qdd)[v]) < 0.05 * np.std(qdd)


def test_zero_phase_no_lag():
    data = generate(BASE, seed=2)
    states = estimate_states(data)
    _, qd, _ = trajectory(data.t, seed=2)
    v = np.nonzero(states.valid)[0]
    errors = [np.std(np.roll(states.qd, k)[v] - qd[v]) for k in (-1, 0, 1)]
    assert int(np.argmin(errors)) == 1


def test_split_at_gaps_with_different_sample_times():
    t = np.concatenate([np.arange(0, 1, 0.01), 3 + np.arange(0, 5, 0.1), 10 + np.arange(0, 1, 0.01)])
    segments = split_segments(t)
    assert [(s.start, s.stop) for s in segments] == [(0, 100), (100, 150), (150, 250)]


def test_velocity_input_and_standstill():
    t = np.arange(0, 20, 0.01)
    qd = np.where(t < 10, 0.0, 2.0) + np.random.default_rng(0).normal(0, 0.01, t.size) * (t >= 10)
    states = estimate_states(AxisData(t=t, u=np.zeros_like(t), qd=qd))
    assert states.q is None
    assert not states.moving[(t > 1) & (t < 9)].any()
    assert states.moving[t > 11].all()
    assert not states.usable[(t > 9.9) & (t < 10.1)].any()
