"""Behaviour every linear filter bank shares: zero state at start, bad samples, run-time writes."""
import numpy as np
import pytest
from scipy import signal

from deployer.testing import Harness
from deployer.core import State
from deployer.core.errors import PropertyTypeError
from blocks.filters.first_order_low_pass import FirstOrderLowPass
from blocks.filters.lead_lag import LeadLag
from blocks.filters.pid import PID
from blocks.filters.second_order_low_passes import SecondOrderLowPasses
from blocks.filters.skewed_notch import SkewedNotch
from blocks.filters.weak_integrators import WeakIntegrators
from filters_support import drive, warnings_of

CASES = {
    "low-pass 2": (SecondOrderLowPasses, {"pole_frequency": [100.0, 40.0], "pole_damping": [0.7, 0.4]}),
    "low-pass 1": (FirstOrderLowPass, {"pole_frequency": [100.0, 40.0]}),
    "lead-lag": (LeadLag, {"zero_frequency": [15.0, 3.3], "pole_frequency": [50.0, 30.0]}),
    "weak integrator": (WeakIntegrators, {"zero_frequency": [20.0, 2.0]}),
    "notch": (SkewedNotch, {"zero_frequency": [35.0, 35.0], "zero_damping": [0.05, 0.0],
                            "pole_frequency": [35.0, 50.0], "pole_damping": [0.5, 0.5]}),
    "pid": (PID, {"kp": [2.0, 1.0], "ki": [10.0, 0.0], "kd": [0.01, 0.0],
                  "derivative_pole_frequency": [100.0, 100.0]}),
}


def make(case):
    cls, props = CASES[case]
    return Harness(cls, {"vector_size": 2, "sampling_time": 0.001, **props})


def reference(h, x):
    return np.stack([signal.lfilter(h.comp.b[i], h.comp.a[i], x[:, i]) for i in range(2)], 1)


@pytest.mark.parametrize("case", CASES)
def test_restart_begins_from_zero_state(case):
    h = make(case)
    x = np.random.default_rng(8).normal(size=(60, 2))
    first = drive(h, x)
    assert h.comp.stop() and h.comp.start()
    np.testing.assert_array_equal(drive(h, x), first)


@pytest.mark.parametrize("case", CASES)
def test_a_nan_element_writes_nan_is_reported_once_and_its_state_holds(case, caplog):
    """Never silent: the bad element writes NaN (a safety downstream sees it; a PID's NaN
    is an invalid effort), its filter does not take the sample in, and it recovers with
    the next good one; the other element is untouched."""
    h = make(case)
    x = np.random.default_rng(9).normal(size=(80, 2))
    xb = x.copy()
    xb[[10, 11, 40], 1] = np.nan
    xb[60, 1] = np.inf
    y = drive(h, xb)
    np.testing.assert_allclose(y[:, 0], reference(h, x)[:, 0], rtol=1e-12, atol=1e-12)
    assert np.isnan(y[[10, 11, 40, 60], 1]).all()
    keep = [k for k in range(80) if k not in (10, 11, 40, 60)]
    np.testing.assert_allclose(y[keep, 1], reference(h, x[keep])[:, 1], rtol=1e-12, atol=1e-12)
    msgs = [m for m in warnings_of(caplog) if "in[1] = nan" in m]
    assert len(msgs) == 1 and msgs[0].startswith("uut: input in[1] = nan: not a finite number")
    assert "writes NaN and its filter keeps its state" in msgs[0]


@pytest.mark.parametrize("case", CASES)
def test_sizes_are_data_missing_elements_read_as_zero_extra_ones_are_ignored(case, caplog):
    """The library's rule (deployer/core/samples.py), reported once per start."""
    h = make(case)
    x = np.random.default_rng(10).normal(size=(30, 2))
    fed = x.copy()
    fed[20, 1] = 0.0  # what the filter reads of the short sample below
    y1 = drive(h, np.hstack([x[:15], np.ones((15, 1))]))  # a third element, ignored
    y2 = drive(h, x[15:20])
    h.feed("in", np.array([x[20, 0]]))  # one element short
    h.step()
    y3 = np.array([h.output("out")])
    y4 = drive(h, x[21:])
    y = np.vstack([y1, y2, y3, y4])
    assert np.isfinite(y).all()
    np.testing.assert_allclose(y, reference(h, fed), rtol=1e-12, atol=1e-12)
    msgs = [m for m in warnings_of(caplog) if "values where 2 are expected" in m]
    assert len(msgs) == 1
    assert msgs[0].startswith("uut: input in received 3 values where 2 are expected: the extra "
                              "elements are ignored")


@pytest.mark.parametrize("case", CASES)
def test_an_unreadable_sample_writes_nan_and_does_not_touch_the_state(case, caplog):
    h = make(case)
    x = np.random.default_rng(12).normal(size=(30, 2))
    y1 = drive(h, x[:15])
    h.feed("in", "not a vector")
    h.step()
    assert np.isnan(h.output("out")).all() and len(h.output("out")) == 2
    y2 = drive(h, x[15:])
    np.testing.assert_allclose(np.vstack([y1, y2]), reference(h, x), rtol=1e-12, atol=1e-12)
    assert any(m.startswith("uut: input in received string 'not a vector', not 2 doubles: it reads as NaN")
               for m in warnings_of(caplog))


@pytest.mark.parametrize("case", CASES)
def test_the_design_cannot_change_while_running(case):
    """Every property shapes the filters at configure: a write while running is refused
    (a valid value as much as NaN), the value and the response stay."""
    h = make(case)
    first = next(p for p in CASES[case][1])
    old = h.comp.property(first).get().copy()
    x = np.random.default_rng(13).normal(size=(40, 2))
    y1 = drive(h, x[:20])
    for prop, bad in ((first, old * 0.5), (first, [np.nan, 1.0]), ("sampling_time", 0.002),
                      ("vector_size", 3)):
        with pytest.raises(PropertyTypeError, match=f"uut.{prop} cannot change while uut runs"):
            h.comp.property(prop).set(bad)
    np.testing.assert_array_equal(h.comp.property(first).get(), old)
    assert h.comp.state == State.Running
    y2 = drive(h, x[20:])
    np.testing.assert_allclose(np.vstack([y1, y2]), reference(h, x), rtol=1e-12, atol=1e-12)
    h.comp.property(first).set(old)  # the same value: nothing changes


def test_writes_only_on_new_data():
    h = make("low-pass 1")
    h.step(5)
    assert h.output("out") is None
    drive(h, [[1.0, 1.0]])
    h.step(3)
    assert len(h.outputs("out")) == 1
