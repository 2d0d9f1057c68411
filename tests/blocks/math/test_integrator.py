"""MATH::Integrator: rectangle rule over the engine clock, reset to initial."""
import logging

import numpy as np
import pytest

from deployer.testing import Harness

from blocks.math.integrator import Integrator
from deployer.core.errors import PropertyTypeError


def test_periodic_feed_integrates_over_the_engine_clock():
    h = Harness(Integrator, {"vector_size": 2})
    assert h.started
    u = np.array([[1.0, -2.0]] * 5 + [[0.5, 4.0]] * 5)
    for row in u:
        h.run({"in": row})
    dt = 0.001
    # the first sample starts the integral; each later one adds u_k * dt
    expected = np.cumsum(np.vstack([np.zeros(2), u[1:] * dt]), axis=0)
    np.testing.assert_allclose(np.array(h.outputs("out")), expected, rtol=1e-12, atol=1e-15)


def test_irregular_event_feed_uses_the_time_between_samples():
    h = Harness(Integrator, {"vector_size": 1})
    gaps = [1, 3, 2, 7]
    total, value = 0.0, 2.0
    h.run({"in": np.array([value])})
    for g in gaps:
        h.step(g - 1)
        h.run({"in": np.array([value])})
        total += value * g * 0.001
    np.testing.assert_allclose(h.output("out"), [total], rtol=1e-9)


def test_start_and_reset_take_the_initial_value():
    h = Harness(Integrator, {"vector_size": 2}, start=False)
    h.feed("initial", np.array([5.0, -5.0]))
    assert h.comp.start()
    h.run({"in": np.array([1.0, 1.0])}, n=11)
    np.testing.assert_allclose(h.output("out"), [5.01, -4.99])
    h.feed("initial", np.array([1.0, 2.0]))
    h.run({"reset": True, "in": np.array([1.0, 1.0])})
    np.testing.assert_array_equal(h.output("out"), [1.0, 2.0])
    h.run({"in": np.array([1.0, 1.0])})
    np.testing.assert_allclose(h.output("out"), [1.001, 2.001])
    h.run({"reset": False})  # false does not reset
    h.run({"in": np.array([1.0, 1.0])})
    np.testing.assert_allclose(h.output("out"), [1.003, 2.003])


def test_a_bad_sample_reads_nan_in_out_and_leaves_the_state_clean(caplog):
    h = Harness(Integrator, {"vector_size": 2})
    h.run({"in": np.array([1.0, 1.0])}, n=3)            # 0.002 each
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.run({"in": np.array([np.inf, 1.0])})
        out = h.output("out")
        assert np.isnan(out[0]) and out[1] == pytest.approx(0.003)
        h.run({"in": np.array([np.nan, 1.0])})
        h.run({"in": np.array([1.0, 1.0])})
    # element 0 lost the two bad intervals and nothing else; element 1 integrated on
    np.testing.assert_allclose(h.output("out"), [0.003, 0.005], rtol=1e-12)
    assert sum("input in received" in r.getMessage() for r in caplog.records) == 1
    h.run({"in": np.array([1.0])})                      # the missing element reads as 0
    np.testing.assert_allclose(h.output("out"), [0.004, 0.005], rtol=1e-12)
    assert h.comp.state.name == "Running"


def test_a_bad_initial_resets_that_element_to_zero_and_flags_it():
    h = Harness(Integrator, {"vector_size": 2})
    h.run({"in": np.array([1.0, 1.0])}, n=2)
    h.feed("initial", np.array([np.nan, 4.0]))
    h.run({"reset": True})
    out = h.output("out")
    assert np.isnan(out[0]) and out[1] == 4.0
    h.run({"in": np.array([1.0, 1.0])})
    np.testing.assert_allclose(h.output("out"), [0.001, 4.001], rtol=1e-12)


def test_vector_size_is_checked_at_configure_and_fixed_while_running():
    h = Harness(Integrator, {"vector_size": 0})
    assert not h.configured and "vector_size" in h.comp.last_error and "at least 1" in h.comp.last_error
    h = Harness(Integrator, {"vector_size": 1})
    with pytest.raises(PropertyTypeError, match="vector_size cannot change while uut runs"):
        h.comp.property("vector_size").set(2)
    assert h.comp.vector_size == 1
