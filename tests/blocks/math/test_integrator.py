"""MATH::Integrator: rectangle rule over the engine clock, reset to initial."""
import numpy as np

from deployer.testing import Harness

from blocks.math.integrator import Integrator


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


def test_bad_sample_is_skipped():
    h = Harness(Integrator, {"vector_size": 1})
    h.run({"in": np.array([1.0])}, n=3)
    h.run({"in": np.array([np.inf])})
    h.run({"in": np.array([1.0])})
    np.testing.assert_allclose(h.output("out"), [0.004])
    assert h.comp.state.name == "Running"
