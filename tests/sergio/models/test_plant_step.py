"""Running a plant's per-cycle function: compiled, or as Python where numba cannot."""
import logging

import numpy as np
import pytest

from sergio.models import plant_step


def _scale(x, k):
    for i in range(x.size):
        x[i] *= k["gain"]


def test_a_call_numba_cannot_type_runs_as_python_with_one_warning(caplog):
    pytest.importorskip("numba")
    x = np.ones(3)
    with caplog.at_level(logging.WARNING, logger="deployer"):
        plant_step.run(_scale, True, x, {"gain": 2.0})    # a dict: no numba type
        plant_step.run(_scale, True, x, {"gain": 2.0})
    assert x.tolist() == [4.0, 4.0, 4.0]
    assert len([r for r in caplog.records if "runs as Python" in r.getMessage()]) == 1


def test_state_arrays_are_writable_float64_and_kept_when_they_are():
    good = np.zeros(4)
    assert plant_step.state_array(good) is good
    frozen = np.zeros(2)
    frozen.flags.writeable = False
    for bad in (np.array([1, 2]), frozen, [0.5, 1.5], np.zeros(6)[::2]):
        a = plant_step.state_array(bad)
        assert a.dtype == np.float64 and a.flags.writeable and a.flags.c_contiguous
        np.testing.assert_array_equal(a, np.asarray(bad, dtype=float))
