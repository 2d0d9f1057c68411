"""FILTERS::FeedForward."""
import numpy as np
import pytest

from deployer.testing import Harness
from deployer.core.errors import PropertyTypeError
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


def test_a_bad_element_gives_a_nan_effort_reported_once(caplog):
    """Never silent: an invalid effort on that element (the Safety downstream trips on
    it), the others computed."""
    h = make()
    h.feed("acc_in", np.zeros(3))
    h.feed("vel_in", np.array([1.0, np.nan, 1.0]))
    h.step()
    out = h.output("out")
    assert np.isnan(out[1]) and out[0] == pytest.approx(21.5) and out[2] == pytest.approx(28.5)
    h.feed("acc_in", np.array([0.0, 0.0, np.inf]))
    h.feed("vel_in", np.ones(3))
    h.step()
    out = h.output("out")
    assert np.isfinite(out[:2]).all() and not np.isfinite(out[2])
    msgs = warnings_of(caplog)
    assert sum("vel_in[1] = nan: not a finite number" in m for m in msgs) == 1
    assert sum("acc_in[2] = inf: not a finite number" in m for m in msgs) == 1


def test_sizes_are_data_missing_elements_read_as_zero(caplog):
    h = make()
    h.feed("vel_in", np.array([1.0, -1.0]))  # the third velocity reads as 0
    h.step()
    np.testing.assert_allclose(h.output("out"), expected(np.array([1.0, -1.0, 0.0]), np.zeros(3)))
    assert any(m.startswith("uut: input vel_in received 2 values where 3 are expected: the missing "
                            "elements read as 0") for m in warnings_of(caplog))


@pytest.mark.parametrize("change, text", [
    ({"viscous_gain": [1.0]}, "uut: property viscous_gain has 1 entry ([1]), vector_size is 3"),
    ({"direction_gain": []}, "uut: property direction_gain has 0 entries ([]), vector_size is 3"),
    ({"coulomb_gain": [1.0, np.inf, 1.0]}, "uut: property coulomb_gain[1] = inf is not a finite number"),
])
def test_gains_of_the_wrong_size_or_not_finite_refuse_start(change, text):
    h = make(**change)
    assert h.configured and not h.started and h.comp.last_error == text


def test_configure_refuses_a_vector_size_below_one():
    h = Harness(FeedForward, {"vector_size": 0})
    assert not h.configured and h.comp.last_error == "uut: property vector_size = 0 must be at least 1"


def test_gains_may_change_while_running_a_bad_write_is_refused_and_the_old_one_kept():
    h = make()
    with pytest.raises(PropertyTypeError, match=r"uut.viscous_gain\[0\] = nan is not a finite number: "
                                                r"refused while uut runs; it stays \[1, 2, 0.5\]"):
        h.comp.property("viscous_gain").set([np.nan, 1.0, 1.0])
    with pytest.raises(PropertyTypeError, match="vector_size cannot change while uut runs"):
        h.comp.property("vector_size").set(2)
    v = np.array([1.0, -1.0, 0.5])
    h.feed("vel_in", v)
    h.step()
    np.testing.assert_allclose(h.output("out"), expected(v, np.zeros(3)), rtol=1e-12)
    h.comp.property("viscous_gain").set([0.0, 0.0, 0.0])
    h.feed("vel_in", v)
    h.step()
    np.testing.assert_allclose(h.output("out"), expected(v, np.zeros(3)) - np.array(GAINS["viscous_gain"]) * v,
                               rtol=1e-12)
