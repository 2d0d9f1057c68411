"""blocks.sources.seeding: run seed, per-component streams."""
import hashlib

import numpy as np
import pytest

from blocks.sources import seeding
from deployer.core import Engine, TaskContext


@pytest.fixture(autouse=True)
def restore_seed():
    old = seeding.global_seed()
    yield
    seeding.set_global_seed(old)


def test_streams_depend_on_run_seed_and_name_only():
    a = seeding.rng_for("noise1", -1, 7).random(5)
    np.testing.assert_array_equal(a, seeding.rng_for("noise1", -1, 7).random(5))
    assert not np.array_equal(a, seeding.rng_for("noise2", -1, 7).random(5))
    assert not np.array_equal(a, seeding.rng_for("noise1", -1, 8).random(5))
    # the derivation the simulated bus uses too
    ref = np.random.default_rng(np.random.SeedSequence([7, seeding.stable_hash("noise1")]))
    np.testing.assert_array_equal(a, ref.random(5))


def test_global_seed_is_the_default_run_seed():
    seeding.set_global_seed(7)
    np.testing.assert_array_equal(seeding.rng_for("n").random(3), seeding.rng_for("n", -1, 7).random(3))


def test_run_seed_comes_from_the_engine_else_the_global_seed():
    seeding.set_global_seed(9)
    comp = TaskContext("c")
    assert seeding.run_seed_of(comp) == 9
    eng = Engine()
    eng.seed = 4
    eng.add(comp)
    assert seeding.run_seed_of(comp) == 4


def test_explicit_seed_ignores_run_seed_and_name():
    a = seeding.rng_for("x", 42, 1).random(3)
    np.testing.assert_array_equal(a, seeding.rng_for("y", 42, 2).random(3))
    np.testing.assert_array_equal(a, np.random.default_rng(42).random(3))


def test_stable_hash_is_fixed():
    # the same in every process and Python version (unlike hash())
    assert seeding.stable_hash("Noise") == int.from_bytes(hashlib.sha256(b"Noise").digest()[:8], "little")


def test_negative_global_seed_is_refused():
    with pytest.raises(ValueError, match="non-negative"):
        seeding.set_global_seed(-3)
