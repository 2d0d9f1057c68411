"""Signal::Statistics: the thesis's figures of merit, NaN handling, transient skip."""
import re

import numpy as np
import pytest

from blocks.signal.statistics import Statistics
from deployer.core.errors import PropertyTypeError
from deployer.testing import Harness


def test_figures_of_merit_match_numpy():
    rng = np.random.default_rng(1)
    data = rng.normal(size=(50, 3))
    h = Harness(Statistics, {"vector_size": 3})
    for row in data:
        h.feed("in", row)
        h.step()
    c = h.comp
    assert c.count == 50
    np.testing.assert_allclose(c.norm2, np.linalg.norm(data, axis=0), rtol=1e-12)
    np.testing.assert_allclose(c.rms, np.sqrt((data ** 2).mean(axis=0)), rtol=1e-12)
    np.testing.assert_allclose(c.maximum, np.abs(data).max(axis=0))
    np.testing.assert_allclose(c.mean, data.mean(axis=0), rtol=1e-12)


def test_nan_is_counted_not_accumulated_and_sizes_are_data(caplog):
    """NaN, inf and unreadable samples count in nan_count only; a longer sample's extra
    elements are ignored and a shorter one's missing elements read as 0, said once."""
    h = Harness(Statistics, {"vector_size": 2})
    for x in ([1.0, 2.0], [np.nan, 0.0], [1.0, 2.0, 30.0], [1.0, -2.0], [0.5], [np.inf, 1.0], "junk"):
        h.feed("in", np.array(x) if not isinstance(x, str) else x)
        h.step()
    assert h.comp.count == 4 and h.comp.nan_count == 3
    assert h.comp.maximum.tolist() == [1.0, 2.0]
    assert h.comp.mean.tolist() == [3.5 / 4, 2.0 / 4]
    msgs = [r.getMessage() for r in caplog.records if "are expected" in r.getMessage()]
    assert len(msgs) == 1 and msgs[0].startswith("uut: input in received 3 values where 2 are expected")


def test_skip_time_ignores_the_transient():
    h = Harness(Statistics, {"vector_size": 1, "skip_time": 0.002})
    for k in range(5):
        h.feed("in", np.array([100.0 if k < 2 else 1.0]))
        h.step()
    assert h.comp.count == 3 and h.comp.maximum[0] == 1.0


def test_bad_size_refuses_configure():
    h = Harness(Statistics, {"vector_size": 0})
    assert not h.configured
    assert h.comp.last_error == "uut: property vector_size = 0 must be at least 1"


def test_bad_writes_while_running_are_refused_and_the_old_values_kept():
    h = Harness(Statistics, {"vector_size": 2})
    h.feed("in", np.array([1.0, -3.0]))
    h.step()
    for prop, bad, text in (("maximum", [5.0], "maximum has 1 entry ([5]), vector_size is 2"),
                            ("skip_time", np.nan, "skip_time = nan is not a finite number"),
                            ("skip_time", -1.0, "skip_time = -1 must be at least 0")):
        with pytest.raises(PropertyTypeError, match=re.escape(f"uut.{text}: refused while uut runs")):
            h.comp.property(prop).set(bad)
    with pytest.raises(PropertyTypeError, match="vector_size cannot change while uut runs"):
        h.comp.property("vector_size").set(3)
    h.feed("in", np.array([2.0, 1.0]))
    h.step()
    assert h.comp.maximum.tolist() == [2.0, 3.0] and h.comp.count == 2 and h.comp.skip_time == 0.0


def test_figures_are_numpys_bit_for_bit():
    """The figures are accumulated on floats: the same bits as numpy's element-wise
    formulas, signed zeros and a NaN put into ``maximum`` from outside included."""
    # Exact on any CPU: +, *, / and sqrt are correctly rounded (IEEE 754) in numpy's SIMD
    # loops and in CPython alike, neither fuses them into an FMA, and nothing here is a
    # transcendental function or a reduction (numpy's pairwise sum is not used).
    rng = np.random.default_rng(2)
    data = rng.normal(size=(300, 3)) * np.array([1e-3, 1.0, 1e100])
    data[::7, 0] = -0.0
    data[::11, 1] = 0.0
    h = Harness(Statistics, {"vector_size": 3})
    sumsq, total, maximum = np.zeros(3), np.zeros(3), np.zeros(3)
    for k, row in enumerate(data):
        if k == 150:  # a script setting a figure while running
            h.comp.property("maximum").set([np.nan, 0.5, -0.0])
            maximum = h.comp.maximum
        h.feed("in", row)
        h.step()
        sumsq, total = sumsq + row * row, total + row
        norm2 = np.sqrt(sumsq)
        maximum = np.maximum(maximum, np.abs(row))
        for name, expected in (("norm2", norm2), ("rms", norm2 / np.sqrt(k + 1)),
                               ("mean", total / (k + 1)), ("maximum", maximum)):
            got = getattr(h.comp, name)
            assert got.dtype == expected.dtype and got.tobytes() == expected.tobytes(), (k, name)
