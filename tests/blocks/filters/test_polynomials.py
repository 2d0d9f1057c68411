"""FILTERS::Polynomials."""
import numpy as np
import pytest
from numpy.polynomial import polynomial as P

from deployer.testing import Harness
from deployer.core.errors import PropertyTypeError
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
    ([-1], "uut: property orders[0] = -1 must be at least 0"),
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
    h.feed("in", "unreadable")
    h.step()
    assert np.isnan(h.output("out")).all()


def test_sizes_are_data_missing_elements_read_as_zero_extra_ones_are_ignored(caplog):
    h = make([1, 1], [[0.0, 2.0], [1.0, 1.0]])
    assert drive(h, [[1.0, 1.0, 5.0], [3.0]]).tolist() == [[2.0, 2.0], [6.0, 1.0]]
    msgs = [m for m in warnings_of(caplog) if "are expected" in m]
    assert len(msgs) == 1 and msgs[0].startswith("uut: input in received 3 values where 2 are expected")


def test_the_real_script_writes_orders_ints_2_one_polynomial_of_order_2():
    """``Thermistor.orders = ints(2)`` (RTT: the value constructor first) is [2]."""
    from deployer.core import Engine
    from deployer.deployment import Deployer
    from deployer.script import Interpreter
    d = Deployer("HARDWARE", Engine())
    Interpreter(d).run_text('loadComponent("Thermistor", "FILTERS::Polynomials")\n'
                            "Thermistor.orders = ints(2)\n"
                            "Thermistor.configure\n"
                            "Thermistor.coefficients1 = array(128.1, -36.73, 1.465)\n")
    comp = d.get_component("Thermistor")
    assert comp.orders == [2] and comp.vector_size == 1
    assert "coefficients1" in comp.properties and "coefficients2" not in comp.properties


def test_coefficients_may_change_while_running_a_bad_write_is_refused_and_the_old_ones_kept():
    h = make([2], [THERMISTOR])
    for bad, words in (([1.0, 2.0], "coefficients1 has 2 entries ([1, 2]), orders[0] + 1 is 3"),
                       ([1.0, np.nan, 2.0], "coefficients1[1] = nan is not a finite number")):
        with pytest.raises(PropertyTypeError) as exc:
            h.comp.property("coefficients1").set(bad)
        assert words in str(exc.value) and "refused while uut runs; it stays [128.1, -36.73, 1.465]" in str(exc.value)
    assert abs(drive(h, [[3.3]]).item() - 22.85) < 0.01
    h.comp.property("coefficients1").set([1.0, 0.0, 1.0])
    assert drive(h, [[3.0]]).item() == 10.0
    with pytest.raises(PropertyTypeError, match="orders cannot change while uut runs"):
        h.comp.property("orders").set([1])
