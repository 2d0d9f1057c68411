"""FILTERS::SecondOrderLowPasses."""
import numpy as np
import pytest
from scipy import signal

from deployer.testing import Harness
from deployer.core import State
from blocks.filters.second_order_low_passes import SecondOrderLowPasses
from filters_support import TS, continuous_at, discrete_at, drive, prewarped, warnings_of


def proto(f, d):
    w = 2 * np.pi * f
    return [1.0], [1 / w**2, 2 * d / w, 1.0]


def make(f, d, **kw):
    props = {"vector_size": len(f), "sampling_time": TS, "pole_frequency": f, "pole_damping": d}
    props.update(kw)
    return Harness(SecondOrderLowPasses, props)


def test_golden_coefficients():
    h = make([100.0], [0.7])
    assert h.configured and h.started
    np.testing.assert_allclose(h.comp.b[0], [0.067655, 0.135310, 0.067655], atol=1e-6, rtol=0)
    np.testing.assert_allclose(h.comp.a[0], [1, -1.146363, 0.416983], atol=1e-6, rtol=0)


def test_response_at_the_pole_equals_the_continuous_filter():
    f, d = [100.0, 20.0, 333.0], [0.7, 0.2, 1.5]
    h = make(f, d)
    for i in range(3):
        hd = discrete_at(h.comp.b[i], h.comp.a[i], f[i])
        assert abs(hd - continuous_at(*proto(f[i], d[i]), f[i])) < 1e-12
        assert abs(abs(hd) - 1 / (2 * d[i])) < 1e-9  # |H(jw)| = 1/(2d) at the pole


def test_time_response_equals_lfilter():
    f, d = [100.0, 45.0], [0.7, 0.5]
    h = make(f, d)
    x = np.random.default_rng(0).normal(size=(500, 2))
    y = drive(h, x)
    for i in range(2):
        np.testing.assert_allclose(y[:, i], signal.lfilter(*prewarped(*proto(f[i], d[i]), f[i]), x[:, i]),
                                   rtol=1e-12, atol=1e-12)


def test_unit_dc_gain():
    h = make([50.0], [0.7])
    y = drive(h, np.ones((300, 1)))
    assert abs(y[-1, 0] - 1.0) < 1e-9


def test_pole_at_nyquist_is_a_pass_through_with_a_warning(caplog):
    h = make([500.0, 100.0], [0.7, 0.7])
    assert h.configured
    msgs = warnings_of(caplog)
    assert any("uut" in m and "pole_frequency[0] = 500 Hz" in m and "pass-through" in m for m in msgs)
    x = np.random.default_rng(3).normal(size=(20, 2))
    y = drive(h, x)
    np.testing.assert_array_equal(y[:, 0], x[:, 0])


@pytest.mark.parametrize("f, d, text", [
    ([100.0, 50.0], [0.7], "uut: property pole_frequency has 2 entries ([100, 50]), vector_size is 1"),
    ([100.0], [0.7, 0.7], "uut: property pole_damping has 2 entries ([0.7, 0.7]), vector_size is 1"),
    ([600.0], [0.7], "uut: property pole_frequency[0] = 600 Hz is above Nyquist (500 Hz at sampling_time 0.001 s)"),
    ([-5.0], [0.7], "uut: property pole_frequency[0] = -5 must be positive"),
    ([0.0], [0.7], "uut: property pole_frequency[0] = 0 must be positive"),
    ([np.inf], [0.7], "uut: property pole_frequency[0] = inf is not a finite number"),
    ([100.0], [-0.1], "uut: property pole_damping[0] = -0.1 must be at least 0"),
    ([100.0], [np.nan], "uut: property pole_damping[0] = nan is not a finite number"),
])
def test_bad_properties_fail_configure(f, d, text):
    h = Harness(SecondOrderLowPasses, {"vector_size": 1, "pole_frequency": f, "pole_damping": d})
    assert not h.configured
    assert h.comp.last_error == text


def test_declared_interface():
    h = make([100.0], [0.7])
    assert set(h.comp.ports) == {"in", "out"} and h.comp.port("in").event
    assert {"vector_size", "sampling_time", "pole_frequency", "pole_damping"} <= set(h.comp.properties)


def test_zero_damping_is_accepted_with_a_warning(caplog):
    h = make([50.0], [0.0])
    assert h.configured
    assert any("pole_damping[0] = 0" in m and "undamped" in m for m in warnings_of(caplog))
    p = np.roots(h.comp.a[0])
    np.testing.assert_allclose(np.abs(p), 1.0, rtol=1e-12)  # poles on the unit circle


REAL_BASE = """\
# the real base_controller.ops, in short: 3 joint errors into a 4-channel error filter
var double TS = 0.001
loadComponent("Ref", "SOURCES::ConstantSignal")
setActivity("Ref", TS, HighestPriority, ORO_SCHED_RT)
Ref.vector_size = 3
Ref.value = array(0.3, -0.2, 0.5)
Ref.configure
loadComponent("Pos", "SOURCES::ConstantSignal")
setActivity("Pos", TS, HighestPriority, ORO_SCHED_RT)
Pos.vector_size = 3
Pos.value = array(0.1, 0.1, 0.1)
Pos.configure
loadComponent("Enable", "SOURCES::ConstantBool")
setActivity("Enable", TS, HighestPriority, ORO_SCHED_RT)
Enable.value = true
Enable.configure
loadComponent("BASE_Controller", "FILTERS::Controller")
setActivity("BASE_Controller", 0.0, HighestPriority, ORO_SCHED_RT)
BASE_Controller.vector_size = 3
BASE_Controller.sampling_time = TS
BASE_Controller.number_of_refports = 1
BASE_Controller.refinport_sizes = ints (3)
BASE_Controller.gains = array(1.0, 1.0, 1.0)
BASE_Controller.configure
loadComponent("BASE_ErrorFilter", "FILTERS::SecondOrderLowPasses")
setActivity("BASE_ErrorFilter", 0.0, HighestPriority, ORO_SCHED_RT)
BASE_ErrorFilter.vector_size = 4
BASE_ErrorFilter.sampling_time = TS
BASE_ErrorFilter.pole_frequency = array(100.0, 100.0, 100.0, 100.0)
BASE_ErrorFilter.pole_damping = array(0.7, 0.7, 0.7, 0.7)
BASE_ErrorFilter.configure
connect("Ref.out", "BASE_Controller.ref_in1", ConnPolicy())
connect("Pos.out", "BASE_Controller.pos_in", ConnPolicy())
connect("Enable.out", "BASE_Controller.enable", ConnPolicy())
connect("BASE_Controller.jointErrors", "BASE_ErrorFilter.in", ConnPolicy())
Ref.start
Pos.start
Enable.start
BASE_Controller.start
BASE_ErrorFilter.start
"""


def test_the_real_base_feeds_three_joint_errors_to_four_channels(caplog):
    """SERGIO's base script, unchanged: ``refinport_sizes = ints (3)`` is one reference
    port of 3, and the 4-channel error filter reads the missing 4th error as 0 (said
    once), so it writes 4 finite values, the first 3 the filtered errors."""
    from deployer.core import Engine
    from deployer.deployment import Deployer
    from deployer.script import Interpreter
    d = Deployer("HARDWARE", Engine())
    Interpreter(d).run_text(REAL_BASE, "base_controller.ops")
    ctrl, filt = d.get_component("BASE_Controller"), d.get_component("BASE_ErrorFilter")
    assert ctrl.refinport_sizes == [3] and ctrl.port("ref_in1").size == 3
    assert filt.state == State.Running
    outs = []
    for _ in range(300):
        d.engine_.step()
        outs.append(filt.port("out").last)
    outs = np.array(outs[5:])
    assert outs.shape[1] == 4 and np.isfinite(outs).all()
    assert (outs[:, 3] == 0.0).all()
    np.testing.assert_allclose(outs[-1, :3], [0.2, -0.3, 0.4], atol=1e-9)  # unit DC gain
    msgs = [m for m in warnings_of(caplog) if m.startswith("BASE_ErrorFilter: input in received")]
    assert msgs == ["BASE_ErrorFilter: input in received 3 values where 4 are expected: the missing "
                    "elements read as 0 (RTT checks the type of a connection, not the size) "
                    "(reported once until the next start)"]
