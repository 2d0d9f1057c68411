"""MATH::Demux: split a vector into consecutive parts."""
import numpy as np

from deployer.testing import Harness

from blocks.math.demux import Demux


def test_splits_into_consecutive_parts():
    h = Harness(Demux, {"number_of_outputs": 3, "output_sizes": [1, 3, 2]})
    assert h.started
    assert h.comp.ports["in"].size == 6 and h.comp.ports["in"].event
    x = np.arange(6.0)
    h.feed("in", x)
    h.step()
    for name, part in zip(("out1", "out2", "out3"), np.split(x, [1, 4])):
        np.testing.assert_array_equal(h.output(name), part)


def test_wrong_size_is_skipped_and_reconfigure_does_not_duplicate():
    h = Harness(Demux, {"number_of_outputs": 2, "output_sizes": [1, 1]})
    h.run({"in": np.arange(3.0)})
    assert h.output("out1") is None and h.comp.state.name == "Running"
    comp = h.comp
    assert comp.stop() and comp.cleanup()
    comp.number_of_outputs, comp.output_sizes = 1, [2]
    assert comp.configure()
    assert [p for p in comp.ports if p.startswith("out")] == ["out1"]
    assert comp.ports["in"].size == 2
