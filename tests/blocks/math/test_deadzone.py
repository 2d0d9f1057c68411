"""MATH::Deadzone: zero within +-width, shifted by width outside."""
import numpy as np
import pytest

from deployer.testing import Harness

from blocks.math.deadzone import Deadzone
from deployer.core.errors import PropertyTypeError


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
    assert "uut: property width[1] = -0.2 must be at least 0" in h.comp.last_error


def test_nan_reaches_the_output_and_every_sample_writes():
    h = Harness(Deadzone, {"vector_size": 2, "width": [0.5, 0.5]})
    h.run({"in": np.array([np.nan, 2.0])})
    h.run({"in": np.array([3.0])})                  # the missing element reads as 0
    first, second = h.outputs("out")
    assert np.isnan(first[0]) and first[1] == 1.5
    np.testing.assert_array_equal(second, [2.5, 0.0])


def test_a_bad_width_written_while_running_is_refused_and_the_old_one_kept():
    h = Harness(Deadzone, {"vector_size": 2, "width": [0.5, 0.5]})
    for bad, words in (([0.5, -1.0], "width[1] = -1 must be at least 0"),
                       ([0.5], "has 1 entry ([0.5]), vector_size is 2"),
                       ([np.inf, 0.5], "width[0] = inf is not a finite number")):
        with pytest.raises(PropertyTypeError) as err:
            h.comp.property("width").set(bad)
        assert words in str(err.value) and "it stays [0.5, 0.5]" in str(err.value)
    h.run({"in": np.array([1.0, -1.0])})
    np.testing.assert_array_equal(h.output("out"), [0.5, -0.5])
    h.comp.property("width").set([0.0, 2.0])        # a good one takes effect
    h.run({"in": np.array([1.0, -1.0])})
    np.testing.assert_array_equal(h.output("out"), [1.0, 0.0])
