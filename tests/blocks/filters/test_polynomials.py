"""FILTERS::Polynomials."""
import numpy as np
import pytest
from numpy.polynomial import polynomial as P

from deployer.testing import Harness
from blocks.filters.polynomials import Polynomials
from filters_support import drive, warnings_of

THERMISTOR = [128.1, -36.73, 1.465]


def make(orders, coefficients, start=True):
    post = {f"coefficients{i + 1}": c for i, c in enumerate(coefficients)}
    return Harness(Polynomials, {"vector_size": len(orders), "orders": orders}, post=post, start=start)


def test_coefficient_properties_appear_at_configure():
    h = Harness(Polynomials, {"vector_size": 2, "orders": [2, 0]}, start=False)
    assert "coefficients1" in h.comp.properties and "coefficients2" in h.comp.properties
    assert "coefficients3" not in h.comp.properties
    assert h.comp.cleanup()
    assert "coefficients1" not in h.comp.properties


def test_evaluates_ascending_powers_per_element():
    coeffs = [THERMISTOR, [2.0], [0.0, 1.0, 0.0, -0.5]]
    h = make([2, 0, 3], coeffs)
    assert h.started
    x = np.random.default_rng(13).uniform(-3, 3, size=(50, 3))
    y = drive(h, x)
    for i, c in enumerate(coeffs):
        np.testing.assert_allclose(y[:, i], P.polyval(x[:, i], c), rtol=1e-12, atol=1e-12)


def test_sergio_thermistor_reads_about_23_degrees_at_3_3_volts():
    h = make([2], [THERMISTOR])
    assert abs(drive(h, [[3.3]]).item() - 22.85) < 0.01


@pytest.mark.parametrize("coefficients, text", [
    ([[1.0, 2.0]], "uut: property coefficients1 has 2 entries ([1, 2]), orders[0] + 1 is 3"),
    ([[]], "uut: property coefficients1 has 0 entries ([]), orders[0] + 1 is 3"),
])
def test_start_fails_on_coefficients_of_the_wrong_size(coefficients, text):
    h = make([2], coefficients)
    assert not h.started and h.comp.last_error == text


@pytest.mark.parametrize("orders, text", [
    ([1, 2], "uut: property orders has 2 entries ([1, 2]), vector_size is 1"),
    ([-1], "uut: property orders[0] = -1 must not be negative"),
])
def test_configure_fails_on_bad_orders(orders, text):
    h = Harness(Polynomials, {"vector_size": 1, "orders": orders})
    assert not h.configured and h.comp.last_error == text


def test_reconfigure_keeps_the_coefficients_set():
    h = make([1, 1], [[0.0, 2.0], [1.0, 1.0]], start=False)
    assert h.comp.configure()
    assert list(h.comp.property("coefficients1").get()) == [0.0, 2.0]


def test_nan_passes_through_reported_once(caplog):
    h = make([1, 1], [[0.0, 2.0], [1.0, 1.0]])
    y = drive(h, [[np.nan, 1.0], [np.nan, 2.0]])
    assert np.isnan(y[:, 0]).all() and y[:, 1].tolist() == [2.0, 3.0]
    assert len([m for m in warnings_of(caplog) if "in[0] = nan" in m]) == 1
    h.feed("in", np.ones(5))
    h.step()
    assert np.isnan(h.output("out")).all()
