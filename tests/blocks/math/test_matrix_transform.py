"""MATH::MatrixTransform: out = M in, rows as properties function1..functionNrows."""
import logging

import numpy as np
import pytest

from deployer.testing import Harness

from blocks.math.matrix_transform import MatrixTransform
from deployer.core.compiled import NO_JIT_ENV
from deployer.core.errors import PropertyTypeError

# SERGIO's wheel -> robot velocity transform (pseudo-inverse of the mecanum kinematics)
R, L = 0.075, 0.54
KIN = (1 / R) * np.array([[-1, 1, L], [1, 1, L], [1, -1, L], [-1, -1, L]])
PINV = np.linalg.pinv(KIN)


def rows(m):
    return {f"function{i + 1}": list(r) for i, r in enumerate(m)}


def test_rows_are_properties_after_configure_and_output_is_m_times_in():
    h = Harness(MatrixTransform, {"Nrows": 3, "Ncolumns": 4}, post=rows(PINV))
    assert h.started
    w = np.array([1.0, 2.0, -0.5, 0.25])
    h.feed("in", w)
    h.step()
    np.testing.assert_allclose(h.output("out"), PINV @ w, rtol=1e-14)
    assert "function4" not in h.comp.properties


def test_start_fails_when_a_row_is_missing_or_has_the_wrong_length():
    h = Harness(MatrixTransform, {"Nrows": 2, "Ncolumns": 3}, post={"function1": [1.0, 2.0, 3.0]})
    assert not h.started
    assert "function2" in h.comp.last_error and "0 entries" in h.comp.last_error
    h = Harness(MatrixTransform, {"Nrows": 2, "Ncolumns": 3},
                post={"function1": [1.0, 2.0, 3.0], "function2": [1.0, 2.0]})
    assert not h.started and "function2" in h.comp.last_error and "Ncolumns" in h.comp.last_error


def test_row_changed_while_running_takes_effect_and_a_bad_one_is_refused():
    h = Harness(MatrixTransform, {"Nrows": 1, "Ncolumns": 2}, post={"function1": [1.0, 1.0]})
    h.run({"in": np.array([1.0, 2.0])})
    assert h.output("out").tolist() == [3.0]
    h.comp.property("function1").set([2.0, 0.0])
    h.run({"in": np.array([1.0, 2.0])})
    assert h.output("out").tolist() == [2.0]
    for bad, words in (([2.0], "function1 has 1 entry ([2]), Ncolumns is 2"),
                       ([np.nan, 1.0], "function1[0] = nan is not a finite number")):
        with pytest.raises(PropertyTypeError) as err:
            h.comp.property("function1").set(bad)
        assert words in str(err.value) and "it stays [2, 0]" in str(err.value)
    h.run({"in": np.array([1.0, 2.0])})
    assert h.output("out").tolist() == [2.0] and h.comp.state.name == "Running"
    with pytest.raises(PropertyTypeError, match="Ncolumns cannot change while uut runs"):
        h.comp.property("Ncolumns").set(3)


def test_nan_in_the_input_reaches_every_output(caplog):
    h = Harness(MatrixTransform, {"Nrows": 2, "Ncolumns": 2},
                post={"function1": [1.0, 0.0], "function2": [1.0, 1.0]})
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h.run({"in": np.array([1.0, np.nan])})
        assert np.isnan(h.output("out")).all()   # 0 * NaN is NaN: no row hides it
        h.run({"in": np.array([3.0])})              # the missing element reads as 0
    assert h.output("out").tolist() == [3.0, 3.0]
    assert any("input in received 1 values where 2 are expected" in r.getMessage()
               for r in caplog.records)


def test_cleanup_removes_the_row_properties():
    comp = MatrixTransform("mt")
    comp.Nrows, comp.Ncolumns = 2, 2
    assert comp.configure()
    comp.property("function1").set([1.0, 0.0])
    assert comp.configure()
    assert comp.function1.tolist() == [1.0, 0.0]  # a second configure keeps the value
    assert comp.cleanup()
    assert "function1" not in comp.properties
    comp.Nrows = 1
    assert comp.configure()
    assert set(p for p in comp.properties if p.startswith("function")) == {"function1"}


SPECIALS = np.array([0.0, -0.0, np.nan, np.inf, -np.inf, 1e-310, -1e-310, 1e300, -1e300])


def test_dot_gives_the_bits_of_matmul_on_the_shapes_it_is_used_for():
    """The component computes M.dot(x) for matrices of more than one row and column: the
    same BLAS gemv call as M @ x. Checked here, special values included."""
    # Exact is right: one BLAS routine, in one process, on the same operands. OpenBLAS
    # picks its kernels by CPU (FMA or not: the bits of M @ x differ between machines),
    # but then for both calls alike. Against a product summed by hand it would not hold.
    rng = np.random.default_rng(3)
    with np.errstate(all="ignore"):
        for shape in [(3, 4), (4, 3), (2, 4), (4, 4), (2, 2), (6, 5)]:
            for k in range(3000):
                m = rng.normal(size=shape) * rng.choice([1e-3, 1.0, 1e3])
                x = rng.normal(size=shape[1])
                if k % 2:
                    m.flat[rng.integers(m.size, size=2)] = rng.choice(SPECIALS, 2)
                if k % 5 == 0:
                    m[:] = rng.choice([0.0, -0.0, 1.0, -1.0], size=shape)
                    x[:] = rng.choice([0.0, -0.0, 1.0, -1.0], size=shape[1])
                assert m.dot(x).tobytes() == (m @ x).tobytes(), (m, x)


@pytest.mark.parametrize("compiled", [False, True])
def test_output_is_matmul_for_every_shape_and_layout(compiled, monkeypatch):
    # the Python step has numpy's bits; compiled, the step is numba's matmul (BLAS's gemv
    # for every shape, where numpy takes a dot product for a row), equal to rounding
    monkeypatch.setenv(NO_JIT_ENV, "0" if compiled else "1")
    rng = np.random.default_rng(4)
    for nr, nc in [(1, 3), (3, 1), (1, 1), (3, 4), (2, 4)]:
        m = rng.normal(size=(nr, nc))
        m.flat[0] = -0.0
        h = Harness(MatrixTransform, {"Nrows": nr, "Ncolumns": nc}, post=rows(m))
        for k in range(20):
            x = rng.normal(size=2 * nc)[::2] if k % 2 else rng.normal(size=nc)  # strided or not
            if k % 3 == 0:
                x = np.where(rng.random(nc) < 0.5, -0.0, x)
            h.feed("in", x)
            h.step()
            if compiled:
                np.testing.assert_allclose(h.output("out"), h.comp.matrix @ x, rtol=1e-14, atol=1e-15)
            else:
                assert h.output("out").tobytes() == (h.comp.matrix @ x).tobytes()
