"""Seeds of the random sources: one seed per run, one stream per component derived from
it and the component's name, so runs are bit-repeatable and no two sources share a stream.

The run seed is the engine's ``seed`` (the deployer's ``--seed N`` sets it); a component
outside an engine (or an engine without one) uses the module-level global seed of
``set_global_seed``. The derivation ``SeedSequence([run_seed, stable_hash(name)])`` is the
one the simulated EtherCAT bus uses too.
"""
from __future__ import annotations

import hashlib
from typing import Any

import numpy as np

_global_seed = 0


def set_global_seed(n: int) -> None:
    """Set the run seed used where no engine provides one."""
    global _global_seed
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ValueError(f"the global seed must be a non-negative integer, got {n!r}")
    _global_seed = int(n)


def global_seed() -> int:
    """The module-level seed (0 unless set)."""
    return _global_seed


def stable_hash(text: str) -> int:
    """A 64-bit hash of ``text`` that is the same in every process (unlike ``hash``)."""
    return int.from_bytes(hashlib.sha256(text.encode("utf-8")).digest()[:8], "little")


def run_seed_of(comp: Any) -> int:
    """The run seed a component derives from: its engine's ``seed``, else the global seed."""
    seed = getattr(getattr(comp, "engine", None), "seed", None)
    return _global_seed if seed is None else int(seed)


def rng_for(component_name: str, seed_property: int | None = -1,
            run_seed: int | None = None) -> np.random.Generator:
    """The random generator of one component.

    ``seed_property >= 0`` (the component's ``seed`` set explicitly) seeds it directly,
    independent of the run; a negative value or None derives the stream from ``run_seed``
    (default: the global seed) and a stable hash of ``component_name``.
    """
    if seed_property is not None and seed_property >= 0:
        return np.random.default_rng(int(seed_property))
    run = _global_seed if run_seed is None else int(run_seed)
    return np.random.default_rng(np.random.SeedSequence([run, stable_hash(component_name)]))
