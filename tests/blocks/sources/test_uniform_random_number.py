"""SOURCES::UniformRandomNumber: bounds, repeatability, seeds."""
import numpy as np
import pytest

from deployer.testing import Harness

from blocks.sources.uniform_random_number import UniformRandomNumber
from deployer.core.errors import PropertyTypeError

PROPS = {"vector_size": 2, "minimum": [-1.0, 10.0], "maximum": [1.0, 10.5]}


def run(props, name="noise", n=2000, run_seed=0):
    h = Harness(UniformRandomNumber, props, name=name, period=0.001, start=False)
    h.engine.seed = run_seed  # what the deployer's --seed sets
    assert h.comp.start(), h.comp.last_error
    h.step(n)
    return np.array(h.outputs("out"))


def test_samples_lie_in_range_and_fill_it():
    x = run(PROPS)
    assert np.all(x >= [-1.0, 10.0]) and np.all(x < [1.0, 10.5])
    np.testing.assert_allclose(x.mean(axis=0), [0.0, 10.25], atol=0.05)
    np.testing.assert_allclose(x.std(axis=0), [2 / np.sqrt(12), 0.5 / np.sqrt(12)], rtol=0.06)


def test_runs_are_bit_repeatable_and_follow_the_seeds():
    a, b = run(PROPS, n=50, run_seed=3), run(PROPS, n=50, run_seed=3)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, run(PROPS, name="other", n=50, run_seed=3))
    assert not np.array_equal(a, run(PROPS, n=50, run_seed=4))
    c = run({**PROPS, "seed": 11}, n=50, run_seed=3)
    np.testing.assert_array_equal(c, run({**PROPS, "seed": 11}, name="other", n=50, run_seed=5))
    rng = np.random.default_rng(11)
    np.testing.assert_array_equal(c[0], rng.uniform([-1.0, 10.0], [1.0, 10.5]))


def test_start_fails_when_minimum_exceeds_maximum():
    h = Harness(UniformRandomNumber, {**PROPS, "minimum": [2.0, 10.0]}, period=0.001)
    assert not h.started
    assert ("uut: property minimum exceeds maximum at element(s) [0]: minimum [2, 10], "
            "maximum [1, 10.5]") in h.comp.last_error
    h = Harness(UniformRandomNumber, {**PROPS, "seed": -2}, period=0.001)
    assert not h.started and "seed" in h.comp.last_error and "-2 must be at least -1" in h.comp.last_error


def test_bounds_written_while_running_are_checked_and_a_bad_write_keeps_the_old_ones():
    h = Harness(UniformRandomNumber, PROPS, period=0.001)
    with pytest.raises(PropertyTypeError, match=r"maximum is below minimum at element\(s\) \[1\]"):
        h.comp.property("maximum").set([1.0, 9.0])
    with pytest.raises(PropertyTypeError, match=r"minimum has 1 entry"):
        h.comp.property("minimum").set([0.0])
    h.step(200)
    x = np.array(h.outputs("out"))
    assert len(x) == 200 and np.all(x >= [-1.0, 10.0]) and np.all(x < [1.0, 10.5])
