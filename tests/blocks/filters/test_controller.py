"""FILTERS::Controller: error, gain, the fixed filter chain, enable, ports made at configure."""
import itertools

import numpy as np
import pytest
from scipy import signal

from deployer.testing import Harness
from deployer.core.errors import PropertyTypeError
from blocks.filters.controller import Controller
from filters_support import TS, prewarped, warnings_of

N = 3
PARAMS = {
    "gains": [180.0, 180.0, 80.0],
    "zero_freq_WeakIntegrator": [30.0, 30.0, 7.0],
    "zero_freq_LeadLag": [3.3, 5.0, 10.0], "pole_freq_LeadLag": [30.0, 40.0, 60.0],
    "zero_freq_Notch": [35.0, 35.0, 90.0], "zero_damp_Notch": [0.05, 0.0, 0.1],
    "pole_freq_Notch": [35.0, 40.0, 90.0], "pole_damp_Notch": [0.5, 0.4, 0.6],
    "pole_freq_LowPass": [200.0, 200.0, 200.0], "pole_damp_LowPass": [0.7, 0.7, 0.7],
}
ALL = ["WeakIntegrator", "LeadLag", "Notch", "LowPass"]


def make(controllers, refs=(N,), nffw=0, start=True, **change):
    props = {"vector_size": N, "sampling_time": TS, "number_of_refports": len(refs),
             "refinport_sizes": list(refs), "number_of_ffwports": nffw,
             "controllers": list(controllers), **PARAMS, **change}
    return Harness(Controller, props, start=start)


def reference_chain(controllers, e):
    """Independent: gain then WI, LL, notch, LP (that order) with scipy, per element."""
    p = {k: np.array(v) for k, v in PARAMS.items()}
    out = np.empty_like(e)
    for i in range(N):
        u = p["gains"][i] * e[:, i]
        if "WeakIntegrator" in controllers:
            fz = p["zero_freq_WeakIntegrator"][i]
            u = signal.lfilter(*prewarped([1.0, 2 * np.pi * fz], [1.0, 0.0], fz), u)
        if "LeadLag" in controllers:
            fz, fp = p["zero_freq_LeadLag"][i], p["pole_freq_LeadLag"][i]
            u = signal.lfilter(*prewarped([1 / (2 * np.pi * fz), 1], [1 / (2 * np.pi * fp), 1],
                                          np.sqrt(fz * fp)), u)
        if "Notch" in controllers:
            wz, wp = 2 * np.pi * p["zero_freq_Notch"][i], 2 * np.pi * p["pole_freq_Notch"][i]
            dz, dp = p["zero_damp_Notch"][i], p["pole_damp_Notch"][i]
            u = signal.lfilter(*prewarped([1 / wz**2, 2 * dz / wz, 1], [1 / wp**2, 2 * dp / wp, 1],
                                          np.sqrt(wz * wp) / (2 * np.pi)), u)
        if "LowPass" in controllers:
            w, d = 2 * np.pi * p["pole_freq_LowPass"][i], p["pole_damp_LowPass"][i]
            u = signal.lfilter(*prewarped([1.0], [1 / w**2, 2 * d / w, 1], w / (2 * np.pi)), u)
        out[:, i] = u
    return out


def run(h, ref, pos, enable=None, ffw=()):
    """One tick per row; ``enable`` a bool per row (None: always true)."""
    outs, errs, refs = [], [], []
    for k in range(len(pos)):
        h.feed("enable", True if enable is None else bool(enable[k]))
        h.feed("ref_in1", ref[k])
        for j, f in enumerate(ffw):
            h.feed(f"ffw_in{j + 1}", f[k])
        h.feed("pos_in", pos[k])
        h.step()
        outs.append(h.output("out"))
        errs.append(h.output("jointErrors"))
        refs.append(h.output("references"))
    return np.array(outs), np.array(errs), np.array(refs)


def signals(steps=400, seed=20):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(steps, N)), rng.normal(size=(steps, N))


def test_filters_apply_in_the_fixed_order_whatever_the_order_of_the_strings():
    ref, pos = signals()
    want = reference_chain(ALL, ref - pos)
    results = []
    for perm in list(itertools.permutations(ALL))[::5]:
        out, err, _ = run(make(perm), ref, pos)
        np.testing.assert_allclose(err, ref - pos, rtol=0, atol=0)
        results.append(out)
    for out in results:
        np.testing.assert_array_equal(out, results[0])
    assert [s.name for s in make(ALL[::-1]).comp.stages] == ALL
    np.testing.assert_allclose(results[0], want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


@pytest.mark.parametrize("chosen", [[], ["LowPass", "WeakIntegrator"], ["LeadLag"], ["Notch", "LowPass"]])
def test_subsets_of_the_chain(chosen):
    ref, pos = signals(200, seed=21)
    out, _, _ = run(make(chosen), ref, pos)
    want = reference_chain(chosen, ref - pos)
    np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


def test_while_disabled_out_is_zero_and_the_filters_hold():
    ref, pos = signals(300, seed=22)
    enable = np.ones(300, dtype=bool)
    enable[100:180] = False
    h = make(["WeakIntegrator", "LowPass"])
    out, err, _ = run(h, ref, pos, enable)
    assert (out[100:180] == 0).all()
    np.testing.assert_allclose(err, ref - pos, atol=0)  # the error is reported regardless
    keep = enable.nonzero()[0]
    want = reference_chain(["WeakIntegrator", "LowPass"], (ref - pos)[keep])
    np.testing.assert_allclose(out[keep], want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


def test_enable_never_written_means_disabled():
    h = make(["WeakIntegrator"])
    h.feed("ref_in1", np.ones(N))
    h.feed("pos_in", np.zeros(N))
    h.step()
    assert h.output("out").tolist() == [0.0] * N
    assert h.output("jointErrors").tolist() == [1.0] * N


def test_stop_writes_zeros_and_restart_begins_from_zero_state():
    ref, pos = signals(150, seed=23)
    h = make(ALL)
    first, _, _ = run(h, ref, pos)
    assert np.abs(first[-1]).max() > 0
    assert h.comp.stop()
    assert h.output("out").tolist() == [0.0] * N
    assert h.comp.start()
    again, _, _ = run(h, ref, pos)
    np.testing.assert_array_equal(again, first)


def test_start_fails_without_enable():
    h = make(ALL, start=False)
    h.comp.port("enable").disconnect()
    assert not h.comp.start()
    assert h.comp.last_error.startswith("uut: input enable is not connected")


def test_ports_made_at_configure_and_the_reference_mux():
    h = make(["LowPass"], refs=(2, 1), nffw=2)
    names = set(h.comp.ports)
    assert {"pos_in", "enable", "ref_in1", "ref_in2", "ffw_in1", "ffw_in2", "out", "jointErrors",
            "references"} == names
    assert h.comp.port("ref_in1").size == 2 and h.comp.port("ref_in2").size == 1
    assert h.comp.port("pos_in").event and not h.comp.port("ref_in1").event
    h.feed("enable", True)
    h.feed("ref_in1", np.array([1.0, 2.0]))
    h.feed("ref_in2", np.array([3.0]))
    h.feed("ffw_in1", np.array([10.0, 20.0, 30.0]))
    h.feed("ffw_in2", np.array([1.0, 1.0, 1.0]))
    h.feed("pos_in", np.array([0.5, 0.5, 0.5]))
    h.step()
    assert h.output("references").tolist() == [1.0, 2.0, 3.0]
    assert h.output("jointErrors").tolist() == [0.5, 1.5, 2.5]
    lp = reference_chain(["LowPass"], np.array([[0.5, 1.5, 2.5]]))[0]
    np.testing.assert_allclose(h.output("out"), lp + [11.0, 21.0, 31.0], rtol=1e-12)


def test_reconfigure_keeps_connections_and_drops_surplus_ports():
    h = make([], refs=(2, 1), nffw=1, start=False)
    h.comp.property("number_of_ffwports").set(0)
    assert h.comp.configure()
    assert "ffw_in1" not in h.comp.ports
    assert h.comp.port("ref_in1").connected() and h.comp.port("ref_in2").connected()
    h.comp.property("number_of_refports").set(1)
    h.comp.property("refinport_sizes").set([3])
    assert h.comp.configure()
    assert "ref_in2" not in h.comp.ports
    assert h.comp.port("ref_in1").size == 3 and not h.comp.port("ref_in1").connected()  # resized: new
    assert h.comp.cleanup() and "ref_in1" not in h.comp.ports


def test_bad_measurement_gives_a_nan_effort_on_that_element_and_its_filters_hold(caplog):
    """Never silent: the element with a NaN error writes NaN (an invalid effort, on which
    the Safety trips) and its filters do not take the sample in; the others run on."""
    ref, pos = signals(100, seed=24)
    posb = pos.copy()
    posb[50, 1] = np.nan
    h = make(["WeakIntegrator", "LowPass"])
    out, err, _ = run(h, ref, posb)
    assert np.isnan(out[50, 1]) and np.isnan(err[50, 1])
    assert np.isfinite(np.delete(out, 50, axis=0)).all() and np.isfinite(out[50, [0, 2]]).all()
    want = reference_chain(["WeakIntegrator", "LowPass"], ref - pos)
    np.testing.assert_allclose(out[:, 0], want[:, 0], rtol=1e-12, atol=1e-12 * np.abs(want).max())
    keep = [k for k in range(100) if k != 50]
    want1 = reference_chain(["WeakIntegrator", "LowPass"], (ref - pos)[keep])[:, 1]
    np.testing.assert_allclose(out[keep, 1], want1, rtol=1e-12, atol=1e-12 * np.abs(want1).max())
    msgs = [m for m in warnings_of(caplog) if "not a finite number" in m]
    assert len(msgs) == 1 and msgs[0].startswith("uut: input pos_in[1] = nan: not a finite number; "
                                                 "that element's effort is NaN")


def test_a_nan_reference_or_feedforward_makes_that_effort_nan(caplog):
    h = make(["LowPass"], nffw=1)
    ref, pos = np.ones((4, N)), np.zeros((4, N))
    ref[1, 2] = np.inf
    ffw = np.zeros((4, N))
    ffw[2, 0] = np.nan
    out, err, _ = run(h, ref, pos, ffw=[ffw])
    assert np.isinf(err[1, 2]) and np.isnan(out[1, 2]) and np.isfinite(np.delete(out[1], 2)).all()
    assert np.isnan(out[2, 0]) and np.isfinite(out[2, 1:]).all() and np.isfinite(out[3]).all()
    msgs = warnings_of(caplog)
    assert any(m.startswith("uut: input ref_in1[2] = inf: not a finite number") for m in msgs)
    assert any(m.startswith("uut: input ffw_in1[0] = nan: not a finite number") for m in msgs)


def test_sizes_are_data_a_short_measurement_reads_zeros(caplog):
    """The library's rule: the missing elements of a short sample read as 0, extra ones
    are ignored, each said once; the controller computes on with finite efforts."""
    h = make(["LowPass"])
    h.feed("enable", True)
    h.feed("ref_in1", np.array([1.0, 2.0, 3.0]))
    h.feed("pos_in", np.array([0.5, 0.5]))
    h.step()
    assert h.output("jointErrors").tolist() == [0.5, 1.5, 3.0]
    assert np.isfinite(h.output("out")).all()
    h.feed("ref_in1", np.array([1.0, 2.0, 3.0, 4.0]))
    h.feed("pos_in", np.zeros(3))
    h.step()
    assert h.output("references").tolist() == [1.0, 2.0, 3.0]
    msgs = [m for m in warnings_of(caplog) if "are expected" in m]
    assert len(msgs) == 2
    assert msgs[0].startswith("uut: input pos_in received 2 values where 3 are expected: the missing "
                              "elements read as 0")
    assert msgs[1].startswith("uut: input ref_in1 received 4 values where 3 are expected: the extra "
                              "elements are ignored")


def test_gains_may_change_while_running_a_bad_write_is_refused_and_the_old_gains_kept():
    ref, pos = signals(20, seed=26)
    h = make([])
    out, _, _ = run(h, ref[:10], pos[:10])
    np.testing.assert_allclose(out, (ref - pos)[:10] * PARAMS["gains"], rtol=1e-15)
    for bad, words in (([1.0, 2.0], "gains has 2 entries ([1, 2]), vector_size is 3"),
                       ([1.0, np.nan, 1.0], "gains[1] = nan is not a finite number")):
        with pytest.raises(PropertyTypeError) as exc:
            h.comp.property("gains").set(bad)
        assert words in str(exc.value) and "refused while uut runs; it stays [180, 180, 80]" in str(exc.value)
    h.comp.property("gains").set([1.0, 2.0, 3.0])
    out, _, _ = run(h, ref[10:], pos[10:])
    np.testing.assert_allclose(out, (ref - pos)[10:] * [1.0, 2.0, 3.0], rtol=1e-15)


@pytest.mark.parametrize("prop, value", [
    ("pole_freq_LowPass", [100.0, 100.0, 100.0]), ("controllers", ["LowPass", "Notch"]),
    ("vector_size", 2), ("refinport_sizes", [2, 1]), ("sampling_time", 0.002),
    ("zero_freq_Notch", [np.nan] * 3),
])
def test_what_shapes_the_filters_cannot_change_while_running(prop, value):
    h = make(["LowPass"])
    old = h.comp.property(prop).get()
    with pytest.raises(PropertyTypeError, match=f"uut.{prop} cannot change while uut runs"):
        h.comp.property(prop).set(value)
    assert np.array_equal(np.asarray(h.comp.property(prop).get()), np.asarray(old))
    ref, pos = signals(30, seed=27)
    out, _, _ = run(h, ref, pos)
    want = reference_chain(["LowPass"], ref - pos)
    np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


def test_gains_of_the_wrong_size_refuse_start():
    h = make(ALL, gains=[1.0])
    assert h.configured and not h.started
    assert h.comp.last_error == "uut: property gains has 1 entry ([1]), vector_size is 3"


def test_low_pass_at_nyquist_deploys_as_a_pass_through(caplog):
    h = make(["LowPass"], pole_freq_LowPass=[500.0, 200.0, 200.0])
    assert h.configured and h.started
    assert any(m.startswith("uut: property pole_freq_LowPass[0] = 500 Hz") and "LowPass is a pass-through" in m
               for m in warnings_of(caplog))
    out, _, _ = run(h, np.ones((3, N)), np.zeros((3, N)))
    assert out[:, 0].tolist() == [180.0] * 3


def test_parameters_of_unused_filters_are_not_checked():
    h = make(["LowPass"], zero_freq_Notch=[], pole_freq_LeadLag=[9999.0], zero_damp_Notch=[np.nan])
    assert h.configured and h.started


@pytest.mark.parametrize("change, text", [
    ({"controllers": ["LowPass", "Lowpass"]},
     "uut: property controllers[1] = 'Lowpass' is not one of WeakIntegrator, LeadLag, Notch, LowPass "
     "(did you mean LowPass?)"),
    ({"controllers": ["PID"]}, "uut: property controllers[0] = 'PID' is not one of"),
    ({"number_of_refports": 4, "refinport_sizes": [1, 1, 1, 0]}, "uut: property number_of_refports = 4 must be at most 3"),
    ({"number_of_refports": 0, "refinport_sizes": []}, "uut: property number_of_refports = 0 must be at least 1"),
    ({"number_of_ffwports": 4}, "uut: property number_of_ffwports = 4 must be at most 3"),
    ({"refinport_sizes": [2]}, "uut: property refinport_sizes = [2] must sum to vector_size = 3"),
    ({"number_of_refports": 2, "refinport_sizes": [3, 0]}, "uut: property refinport_sizes[1] = 0 must be at least 1"),
    ({"number_of_refports": 2}, "uut: property refinport_sizes has 1 entry ([3]), number_of_refports is 2"),
    ({"pole_freq_LowPass": [200.0, 200.0]}, "uut: property pole_freq_LowPass has 2 entries ([200, 200]), vector_size is 3"),
    ({"zero_freq_Notch": [35.0, 600.0, 10.0]}, "uut: property zero_freq_Notch[1] = 600 Hz is above Nyquist"),
    ({"pole_damp_Notch": [0.5, -0.5, 0.5]}, "uut: property pole_damp_Notch[1] = -0.5 must be at least 0"),
    ({"zero_freq_WeakIntegrator": [0.0, 1.0, 1.0]}, "uut: property zero_freq_WeakIntegrator[0] = 0 must be positive"),
    ({"pole_freq_LeadLag": [30.0, np.nan, 60.0]}, "uut: property pole_freq_LeadLag[1] = nan is not a finite number"),
])
def test_bad_configuration_fails_configure(change, text):
    kw = {"refs": tuple(change.pop("refinport_sizes", [N]))}
    h = make(change.pop("controllers", ALL), **kw, **change)
    assert not h.configured and h.comp.last_error.startswith(text)


def test_a_filter_named_twice_is_applied_once(caplog):
    ref, pos = signals(50, seed=25)
    out, _, _ = run(make(["LowPass", "LowPass"]), ref, pos)
    want = reference_chain(["LowPass"], ref - pos)
    np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    assert any("names LowPass twice" in m for m in warnings_of(caplog))
