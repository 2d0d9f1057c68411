"""SOURCES::SineWave: A sin(2 pi f k Ts + phase) + bias on the engine clock."""
import logging

import numpy as np
import pytest

from deployer.testing import Harness

from blocks.sources.sine_wave import SineWave
from deployer.core.errors import PropertyTypeError

PROPS = {"vector_size": 2, "frequency": [5.0, 50.0], "amplitude": [2.0, 0.5], "phase": [0.3, -1.0],
         "bias": [1.0, 0.0]}


def test_matches_the_formula_sample_by_sample():
    ts = 0.0005
    h = Harness(SineWave, PROPS, period=ts, tick=ts)
    assert h.started
    h.step(400)
    got = np.array(h.outputs("out"))
    k = np.arange(400)[:, None]
    f, a, p, b = (np.array(PROPS[x]) for x in ("frequency", "amplitude", "phase", "bias"))
    np.testing.assert_allclose(got, a * np.sin(2 * np.pi * f * k * ts + p) + b, atol=1e-12)


def test_negative_frequency_fails_start():
    h = Harness(SineWave, {**PROPS, "frequency": [5.0, -1.0]}, period=0.001)
    assert not h.started
    assert "uut: property frequency[1] = -1 must be at least 0" in h.comp.last_error


def test_above_nyquist_warns(caplog):
    with caplog.at_level(logging.WARNING, logger="deployer"):
        h = Harness(SineWave, {**PROPS, "frequency": [5.0, 600.0]}, period=0.001)
    assert h.started
    assert any("Nyquist" in r.getMessage() and "uut" in r.getMessage() for r in caplog.records)


def test_a_bad_write_while_running_is_refused_and_the_sines_go_on():
    h = Harness(SineWave, PROPS, period=0.001)
    h.step(2)
    for prop, bad, words in (("frequency", [5.0, -1.0], "frequency[1] = -1 must be at least 0"),
                             ("amplitude", [1.0], "amplitude has 1 entry ([1]), vector_size is 2"),
                             ("phase", [np.nan, 0.0], "phase[0] = nan is not a finite number")):
        with pytest.raises(PropertyTypeError, match="refused while uut runs") as err:
            h.comp.property(prop).set(bad)
        assert words in str(err.value)
    h.step()
    k, ts = 2, 0.001
    f, a, p, b = (np.array(PROPS[x]) for x in ("frequency", "amplitude", "phase", "bias"))
    np.testing.assert_allclose(h.output("out"), a * np.sin(2 * np.pi * f * k * ts + p) + b, atol=1e-12)
    with pytest.raises(PropertyTypeError, match="vector_size cannot change while uut runs"):
        h.comp.property("vector_size").set(3)
