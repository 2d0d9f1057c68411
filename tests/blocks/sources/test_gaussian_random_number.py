"""SOURCES::GaussianRandomNumber: statistics and repeatability."""
import numpy as np
import pytest
from scipy import stats

from deployer.testing import Harness

from blocks.sources.gaussian_random_number import GaussianRandomNumber
from deployer.core.errors import PropertyTypeError

PROPS = {"vector_size": 2, "mean": [0.0, 3.0], "standard_deviation": [1.0, 0.1], "seed": 5}


def run(props, n=3000):
    h = Harness(GaussianRandomNumber, props, period=0.001)
    assert h.started, h.comp.last_error
    h.step(n)
    return np.array(h.outputs("out"))


def test_samples_are_normal_with_the_given_moments():
    x = run(PROPS)
    for j, (m, s) in enumerate(zip(PROPS["mean"], PROPS["standard_deviation"])):
        assert stats.kstest(x[:, j], "norm", args=(m, s)).pvalue > 0.01
    # white: no correlation between neighbouring samples
    r = np.corrcoef(x[:-1, 0], x[1:, 0])[0, 1]
    assert abs(r) < 0.06


def test_same_seed_same_samples():
    np.testing.assert_array_equal(run(PROPS, 20), run(PROPS, 20))
    assert not np.array_equal(run(PROPS, 20), run({**PROPS, "seed": 6}, 20))


def test_start_refuses_negative_deviation():
    h = Harness(GaussianRandomNumber, {**PROPS, "standard_deviation": [1.0, -0.1]}, period=0.001)
    assert not h.started
    assert "uut: property standard_deviation[1] = -0.1 must be at least 0" in h.comp.last_error


def test_a_bad_write_while_running_is_refused_and_the_noise_goes_on():
    h = Harness(GaussianRandomNumber, PROPS, period=0.001)
    for prop, bad in (("standard_deviation", [1.0, -1.0]), ("mean", [np.nan, 0.0])):
        with pytest.raises(PropertyTypeError, match=f"{prop}.*refused while uut runs"):
            h.comp.property(prop).set(bad)
    h.step(20)
    np.testing.assert_array_equal(np.array(h.outputs("out")), run(PROPS, 20))
