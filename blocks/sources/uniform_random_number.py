"""SOURCES::UniformRandomNumber: uniform noise, repeatable."""
from __future__ import annotations

import numpy as np

from deployer.core import Property, component

from blocks.math._support import ordered

from .random_number import RandomNumber

_MINIMUM_RULE, _MAXIMUM_RULE = ordered("minimum", "maximum")


@component("SOURCES::UniformRandomNumber")
class UniformRandomNumber(RandomNumber):
    """Independent uniform samples in ``[minimum, maximum)`` per element, every period.

    The stream is seeded at start, from ``seed`` if >= 0, else from the run seed (the
    engine's, which the deployer's ``--seed`` sets) and the component name: every run with
    the same seeds is identical, and two sources never share a stream. Start fails unless
    ``minimum`` and ``maximum`` have ``vector_size`` finite entries with ``minimum <=
    maximum``; a write while running that breaks this is refused (the old value stays).
    """

    minimum = Property("array", [], "lower end per element", unit="unit of out", size="vector_size",
                       check=_MINIMUM_RULE)
    maximum = Property("array", [], "upper end per element", unit="unit of out", size="vector_size",
                       check=_MAXIMUM_RULE)

    def draw(self) -> np.ndarray:
        return self.rng.uniform(self.minimum, self.maximum)
