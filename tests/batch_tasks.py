"""Tasks for the batch tests (tests/deployer/test_batch.py): module-level functions of a
module the worker processes can import by name (``tests/`` is on their ``sys.path``:
the pool forks, Dask's local workers are spawned with the parent's path)."""
from __future__ import annotations

import os
import time

import numpy as np


def work(x: int) -> tuple[float, int]:
    """A deterministic number from ``x`` (numpy, seeded), and the pid that computed it."""
    if x < 0:
        raise ValueError(f"negative item {x}")
    return float(np.random.default_rng(x).standard_normal(100).sum()), os.getpid()


def later_first(x: int) -> int:
    """Items finish in reverse order: the first sleeps longest."""
    time.sleep(0.05 * (5 - x))
    return x * x


def die(x: int) -> int:
    """The worker process ends without a word on item 1."""
    if x == 1:
        os._exit(3)
    time.sleep(0.2)
    return x
