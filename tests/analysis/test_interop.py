"""python-control interoperability: a configured Controller as discrete transfer
functions, and FRFs as FrequencyResponseData (Hz here, rad/s there)."""
from __future__ import annotations

import numpy as np
import pytest

control = pytest.importorskip("control")

from analysis.frf import from_response
from analysis.script import controller_model, deploy, find
from blocks.filters.controller import Controller
from deployer.testing import Harness

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]


def test_a_configured_controller_is_a_discrete_transfer_function_per_element():
    h = Harness(Controller, {"vector_size": 2, "sampling_time": 0.001, "number_of_refports": 1,
                             "refinport_sizes": [2], "controllers": ["WeakIntegrator", "LeadLag", "LowPass"],
                             "gains": [180.0, 80.0], "zero_freq_WeakIntegrator": [30.0, 7.0],
                             "zero_freq_LeadLag": [15.0, 15.0], "pole_freq_LeadLag": [50.0, 50.0],
                             "pole_freq_LowPass": [200.0, 200.0], "pole_damp_LowPass": [0.7, 0.7]}, start=False)
    f = np.array([0.5, 3.3, 30.0, 200.0])
    for i, gain in enumerate((180.0, 80.0)):
        tf = h.comp.transfer_function(i)
        assert tf.dt == 0.001 and tf.ninputs == tf.noutputs == 1
        got = tf(np.exp(2j * np.pi * f * 0.001))
        want = np.full(f.size, gain, dtype=complex)
        for _, b, a in h.comp.chain():
            z1 = np.exp(-2j * np.pi * f * 0.001)
            want *= np.polyval(b[i][::-1], z1) / np.polyval(a[i][::-1], z1)
        np.testing.assert_allclose(got, want, rtol=1e-12)


def test_the_analysis_model_of_sergios_base_controller_is_the_same_transfer_function():
    snaps = deploy(ROOT / "sergio" / "base.ops")
    model = controller_model(find(snaps, "Controller", "FILTERS::Controller"))
    f = np.logspace(-1, 2.5, 12)
    for i, tf in enumerate(model.transfer_functions()):
        np.testing.assert_allclose(tf(np.exp(2j * np.pi * f * model.sampling_time)),
                                   model.response(f, [i])[0], rtol=1e-12)


def test_an_frf_in_hz_becomes_frequency_response_data_in_rad_per_s():
    f = np.array([1.0, 10.0, 100.0])
    p = (1.0 / (1j * 2 * np.pi * f)).reshape(1, 1, -1)
    frd = from_response(f, p).to_control()
    np.testing.assert_allclose(frd.omega, 2 * np.pi * f)
    np.testing.assert_allclose(frd.frdata, p)
