"""MATH::Deadzone: zero within +-width, shifted by width outside."""
import numpy as np

from deployer.testing import Harness

from blocks.math.deadzone import Deadzone


def reference(x, w):
    """Independent statement of the convention."""
    return np.array([0.0 if abs(xi) <= wi else xi - np.copysign(wi, xi) for xi, wi in zip(x, w)])


def test_zero_inside_the_band_and_continuous_outside():
    w = [0.5, 0.0, 2.0]
    h = Harness(Deadzone, {"vector_size": 3, "width": w})
    assert h.started
    for x in ([0.3, -0.1, 1.9], [0.5, 0.0, -2.0], [-0.75, 3.0, 5.0], [0.500001, -1e-9, -2.5]):
        h.feed("in", np.array(x))
        h.step()
        np.testing.assert_allclose(h.output("out"), reference(x, w), atol=1e-15)
    np.testing.assert_allclose(h.output("out"), [1e-6, -1e-9, -0.5], atol=1e-12)


def test_start_refuses_negative_width():
    h = Harness(Deadzone, {"vector_size": 2, "width": [0.1, -0.2]})
    assert not h.started
    assert "width" in h.comp.last_error and "-0.2" in h.comp.last_error
