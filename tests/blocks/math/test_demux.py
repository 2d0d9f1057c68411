"""MATH::Demux: split a vector into consecutive parts."""
import numpy as np
import pytest

from deployer.testing import Harness

from blocks.math.demux import Demux
from deployer.core.errors import PropertyTypeError


def test_splits_into_consecutive_parts():
    h = Harness(Demux, {"number_of_outputs": 3, "output_sizes": [1, 3, 2]})
    assert h.started
    assert h.comp.ports["in"].size == 6 and h.comp.ports["in"].event
    x = np.arange(6.0)
    h.feed("in", x)
    h.step()
    for name, part in zip(("out1", "out2", "out3"), np.split(x, [1, 4])):
        np.testing.assert_array_equal(h.output(name), part)


def test_sizes_follow_the_library_rule_and_nan_reaches_the_parts():
    h = Harness(Demux, {"number_of_outputs": 2, "output_sizes": [1, 2]})
    h.run({"in": np.arange(4.0)})                   # the extra element is ignored
    assert h.output("out1").tolist() == [0.0] and h.output("out2").tolist() == [1.0, 2.0]
    h.run({"in": np.array([np.nan, 5.0])})          # the missing element reads as 0
    assert np.isnan(h.output("out1")[0]) and h.output("out2").tolist() == [5.0, 0.0]
    assert len(h.outputs("out1")) == 2 and h.comp.state.name == "Running"


def test_configuration_errors_and_reconfigure_does_not_duplicate():
    h = Harness(Demux, {"number_of_outputs": 2, "output_sizes": [1, 0]})
    assert not h.configured and "output_sizes[1] = 0 must be at least 1" in h.comp.last_error
    h = Harness(Demux, {"number_of_outputs": 0, "output_sizes": []})
    assert not h.configured and "number_of_outputs" in h.comp.last_error
    h = Harness(Demux, {"number_of_outputs": 2, "output_sizes": [1, 1]})
    with pytest.raises(PropertyTypeError, match="output_sizes cannot change while uut runs"):
        h.comp.property("output_sizes").set([2, 1])
    assert h.comp.output_sizes == [1, 1]
    comp = h.comp
    assert comp.stop() and comp.cleanup()
    comp.number_of_outputs, comp.output_sizes = 1, [2]
    assert comp.configure()
    assert [p for p in comp.ports if p.startswith("out")] == ["out1"]
    assert comp.ports["in"].size == 2
