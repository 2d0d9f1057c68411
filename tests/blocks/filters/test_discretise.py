"""The shared maths: prewarped Tustin, the vectorised TDF-II, parallel banks."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from budget import examples
from scipy import signal

from blocks.filters import discretise as dz
from filters_support import TS, continuous_at, discrete_at, prewarped

GOLDEN = {
    "low-pass 100 Hz, 0.7": (dz.low_pass_2(100.0, 0.7),
                             [0.067655, 0.135310, 0.067655], [1, -1.146363, 0.416983]),
    "lead-lag 15/50 Hz": (dz.lead_lag(15.0, 50.0), [3.015894, -2.743803], [1, -0.727909]),
    "weak integrator 20 Hz": (dz.weak_integrator(20.0), [1.062915, -0.937085], [1, -1]),
}


@pytest.mark.parametrize("case", GOLDEN)
def test_golden_coefficients(case):
    proto, b, a = GOLDEN[case]
    d = dz.tustin(proto, TS)
    np.testing.assert_allclose(d.b[0], b, atol=1e-6, rtol=0)
    np.testing.assert_allclose(d.a[0], a, atol=1e-6, rtol=0)
    assert d.a[0, 0] == 1.0


freq = st.floats(0.5, 450.0)
damp = st.floats(0.05, 2.0)


@settings(max_examples=examples(40), deadline=None)
@given(st.one_of(
    st.tuples(st.just("lp1"), freq), st.tuples(st.just("lp2"), freq, damp),
    st.tuples(st.just("ll"), freq, freq), st.tuples(st.just("wi"), freq),
    st.tuples(st.just("notch"), freq, st.floats(0.0, 1.0), freq, damp)))
def test_discrete_equals_continuous_at_the_prewarp_frequency(case):
    kind, *p = case
    proto = {"lp1": dz.low_pass_1, "lp2": dz.low_pass_2, "ll": dz.lead_lag,
             "wi": dz.weak_integrator, "notch": dz.skewed_notch}[kind](*p)
    d = dz.tustin(proto, TS)
    f = float(proto.prewarp[0])
    hd = discrete_at(d.b[0], d.a[0], f)
    hc = continuous_at(proto.num[0], proto.den[0], f)
    assert abs(hd - hc) <= 1e-9 * max(1.0, abs(hc))
    # and it is scipy's prewarped bilinear transform, coefficient for coefficient
    b, a = prewarped(proto.num[0], proto.den[0], f)
    np.testing.assert_allclose(d.b[0], np.pad(b, (len(d.b[0]) - len(b), 0)), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(d.a[0], a, rtol=1e-9, atol=1e-12)


def test_elements_are_designed_independently():
    d = dz.tustin(dz.low_pass_2([100.0, 30.0, 200.0], [0.7, 0.3, 1.0]), TS)
    for i, (f, z) in enumerate([(100.0, 0.7), (30.0, 0.3), (200.0, 1.0)]):
        w = 2 * np.pi * f
        b, a = prewarped([1.0], [1 / w**2, 2 * z / w, 1], f)
        np.testing.assert_allclose(d.b[i], b, rtol=1e-12)
        np.testing.assert_allclose(d.a[i], a, rtol=1e-12)


def test_prewarp_zero_is_the_plain_bilinear_transform():
    proto = dz.Prototype(np.array([[0.0, 2.0]]), np.array([[1.0, 0.0]]), np.array([0.0]))
    b, a = signal.bilinear([2.0], [1.0, 0.0], fs=1 / TS)
    d = dz.tustin(proto, TS)
    np.testing.assert_allclose(d.b[0], b, rtol=1e-12)
    np.testing.assert_allclose(d.a[0], a, rtol=1e-12)


def test_prewarp_at_nyquist_is_a_pass_through_only_for_that_element():
    d = dz.tustin(dz.low_pass_2([500.0, 100.0], [0.7, 0.7]), TS)
    assert d.passthrough.tolist() == [True, False]
    assert d.b[0].tolist() == [1, 0, 0] and d.a[0].tolist() == [1, 0, 0]
    assert not np.allclose(d.b[1], [1, 0, 0])


def test_nyquist_tests_tolerate_rounding_of_computed_frequencies():
    ts = 1.0 / 1000.0
    assert dz.at_nyquist([0.5 / ts, 1 / (2 * ts) * (1 + 1e-12)], ts).all()
    assert not dz.above_nyquist([500.0 * (1 + 1e-12)], ts)[0]
    assert dz.above_nyquist([500.001], ts)[0] and not dz.at_nyquist([499.99], ts)[0]


@pytest.mark.parametrize("order", [0, 1, 2, 3])
def test_tdf2_equals_lfilter(order):
    rng = np.random.default_rng(order)
    n, steps = 3, 400
    a = np.array([np.poly(rng.uniform(-0.9, 0.9, order)) for _ in range(n)]).reshape(n, order + 1)
    b = rng.normal(size=(n, order + 1))
    x = rng.normal(size=(steps, n))
    z = np.zeros((n, order))
    y = np.array([dz.tdf2_step(b, a, z, xk) for xk in x])
    for i in range(n):
        np.testing.assert_allclose(y[:, i], signal.lfilter(b[i], a[i], x[:, i]), rtol=1e-12, atol=1e-12)


def test_tdf2_inactive_elements_hold_their_state_and_give_nan():
    b, a = dz.tustin(dz.low_pass_1([50.0, 50.0]), TS)[:2]
    x = np.random.default_rng(1).normal(size=(50, 2))
    z = np.zeros((2, 1))
    out = []
    for k, xk in enumerate(x):
        active = np.array([True, k % 5 != 0])
        xk = np.where(active, xk, np.nan)
        out.append(dz.tdf2_step(b, a, z, xk, active=active))
    out = np.array(out)
    assert np.isnan(out[::5, 1]).all()
    kept = [k for k in range(50) if k % 5]
    np.testing.assert_allclose(out[kept, 1], signal.lfilter(b[1], a[1], x[kept, 1]), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(out[:, 0], signal.lfilter(b[0], a[0], x[:, 0]), rtol=1e-12, atol=1e-14)


def test_parallel_adds_the_outputs():
    p1 = dz.tustin(dz.low_pass_1([40.0]), TS)
    p2 = dz.tustin(dz.lead_lag([10.0], [80.0]), TS)
    s = dz.parallel(p1, p2)
    x = np.random.default_rng(2).normal(size=300)
    want = signal.lfilter(p1.b[0], p1.a[0], x) + signal.lfilter(p2.b[0], p2.a[0], x)
    np.testing.assert_allclose(signal.lfilter(s.b[0], s.a[0], x), want, rtol=1e-10, atol=1e-12)


def test_pid_parts():
    kp, ki, kd, fd = 2.0, 30.0, 0.05, 80.0
    d = dz.pid(kp, ki, kd, fd, TS)
    wd = 2 * np.pi * fd
    bi, ai = signal.bilinear([ki], [1.0, 0.0], fs=1 / TS)   # trapezoidal integral
    bd, ad = prewarped([kd, 0.0], [1 / wd, 1.0], fd)          # derivative, prewarped at its pole
    for f in (1.0, 10.0, fd, 300.0):
        want = kp + discrete_at(bi, ai, f) + discrete_at(bd, ad, f)
        assert abs(discrete_at(d.b[0], d.a[0], f) - want) < 1e-9 * abs(want)
    # the derivative part equals the continuous one at its pole
    assert abs(discrete_at(bd, ad, fd) - continuous_at([kd, 0.0], [1 / wd, 1.0], fd)) < 1e-12


def _same_bits(x: np.ndarray, y: np.ndarray) -> bool:
    """Equal bits, NaN in the same places (whatever their payload)."""
    nan = np.isnan(x)
    return bool((nan == np.isnan(y)).all()) and x[~nan].tobytes() == y[~nan].tobytes()


@pytest.mark.parametrize("compiled", [False, True])
@pytest.mark.parametrize("order", [0, 1, 2, 3])
def test_the_filter_banks_step_has_the_bits_of_the_numpy_step(order, compiled):
    """LtiFilter.step_kernel (what the filter banks run, interpreted and compiled) against
    tdf2_step's numpy path bit for bit, an element that is not finite masked, inputs with
    signed zeros and huge values included."""
    # Exact on any CPU: both are element-wise *, + and - (correctly rounded everywhere,
    # never fused into an FMA by numpy, CPython or numba without fastmath); no BLAS call,
    # no transcendental.
    from blocks.filters.lti_filter import LtiFilter
    step = LtiFilter.step_kernel
    if compiled:
        step = pytest.importorskip("numba").njit(step)
    rng = np.random.default_rng(10 + order)
    n, steps = 4, 300
    a = np.array([np.poly(rng.uniform(-0.9, 0.9, order)) for _ in range(n)]).reshape(n, order + 1)
    b = rng.normal(size=(n, order + 1))
    x = rng.normal(size=(steps, n))
    x[rng.random(x.shape) < 0.05] = -0.0
    x[rng.random(x.shape) < 0.02] = 1e300
    x[rng.random(x.shape) < 0.02] = np.nan
    x[rng.random(x.shape) < 0.02] = -np.inf
    p = np.concatenate([[float(order)], b.ravel(), a.ravel()])
    state, z = np.zeros(n * order), np.zeros((n, order))
    with np.errstate(all="ignore"):
        for k in range(steps):
            flow, out = np.array([2, 1]), np.zeros(n)
            code = step(p, state, flow, x[k].copy(), out)
            finite = np.isfinite(x[k])
            want = dz.tdf2_step(b, a, z, x[k], active=finite)
            assert _same_bits(out, want) and _same_bits(state.reshape(n, order), z)
            assert code == (0 if finite.all() else 1) and flow[1] == 1
    flow = np.array([1, 1])                      # old data: nothing written, nothing stepped
    assert step(p, state, flow, x[0].copy(), np.zeros(n)) == 0 and flow[1] == 0
    assert _same_bits(state.reshape(n, order), z)
