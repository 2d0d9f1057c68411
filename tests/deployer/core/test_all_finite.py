"""all_finite is np.isfinite(x).all(), faster: checked on arbitrary samples."""
import numpy as np
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays
from budget import examples

from deployer.core.types import all_finite

floats = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=examples(200), deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(0, 6)) | st.tuples(st.integers(0, 3), st.integers(0, 3)),
              elements=floats))
def test_all_finite_equals_numpy_on_float_arrays(x):
    assert all_finite(x) == bool(np.isfinite(x).all())


@settings(max_examples=examples(50), deadline=None)
@given(st.lists(floats, max_size=5))
def test_all_finite_takes_lists_ints_and_scalars(values):
    assert all_finite(values) == bool(np.isfinite(values).all())
    assert all_finite(np.array([1, 2, 3])) and all_finite(2.5) and not all_finite(float("nan"))
