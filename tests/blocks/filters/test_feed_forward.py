"""FILTERS::FeedForward."""
import numpy as np
import pytest

from deployer.testing import Harness
from blocks.filters.feed_forward import FeedForward
from filters_support import warnings_of

GAINS = {"coulomb_gain": [20.0, 80.0, 28.0], "viscous_gain": [1.0, 2.0, 0.5],
         "acceleration_gain": [70.0, 70.0, 7.0], "direction_gain": [0.5, -1.0, 0.0]}


def make(**change):
    return Harness(FeedForward, {"vector_size": 3, **GAINS, **change})


def expected(v, a):
    g = {k: np.array(x) for k, x in GAINS.items()}
    friction = np.where(v > 0, g["coulomb_gain"] + g["direction_gain"],
                        np.where(v < 0, -g["coulomb_gain"] + g["direction_gain"], 0.0))
    return friction + g["viscous_gain"] * v + g["acceleration_gain"] * a


def test_formula_per_element():
    h = make()
    rng = np.random.default_rng(14)
    for _ in range(20):
        v = rng.choice([-1.0, 0.0, 1.0], 3) * rng.uniform(0.1, 2, 3)
        a = rng.normal(size=3)
        h.feed("acc_in", a)
        h.feed("vel_in", v)
        h.step()
        np.testing.assert_allclose(h.output("out"), expected(v, a), rtol=1e-12)


def test_missing_acceleration_counts_as_zero():
    h = make()
    h.feed("vel_in", np.array([1.0, -1.0, 0.0]))
    h.step()
    np.testing.assert_allclose(h.output("out"), expected(np.array([1.0, -1.0, 0.0]), np.zeros(3)))


def test_runs_on_velocity_only():
    h = make()
    h.feed("acc_in", np.ones(3))
    h.step()
    assert h.output("out") is None


def test_bad_element_gives_zero_effort(caplog):
    h = make()
    h.feed("acc_in", np.zeros(3))
    h.feed("vel_in", np.array([1.0, np.nan, 1.0]))
    h.step()
    out = h.output("out")
    assert out[1] == 0.0 and out[0] == pytest.approx(21.5)
    assert any("vel_in[1] = nan" in m for m in warnings_of(caplog))
    h.feed("vel_in", np.ones(2))
    h.step()
    assert h.output("out").tolist() == [0.0, 0.0, 0.0]


@pytest.mark.parametrize("change, text", [
    ({"viscous_gain": [1.0]}, "uut: property viscous_gain has 1 entry ([1]), vector_size is 3"),
    ({"direction_gain": []}, "uut: property direction_gain has 0 entries ([]), vector_size is 3"),
])
def test_gains_of_the_wrong_size_fail_configure(change, text):
    h = make(**change)
    assert not h.configured and h.comp.last_error == text
