"""SOURCES::UniformRandomNumber: uniform noise, repeatable."""
from __future__ import annotations

import numpy as np

from deployer.core import Property, component

from .random_number import RandomNumber


@component("SOURCES::UniformRandomNumber")
class UniformRandomNumber(RandomNumber):
    """Independent uniform samples in ``[minimum, maximum)`` per element, every period.

    The stream is seeded at start, from ``seed`` if >= 0, else from the run seed (the
    engine's, which the deployer's ``--seed`` sets) and the component name: every run with
    the same seeds is identical, and two sources never share a stream.
    """

    minimum = Property("array", [], "lower end per element", unit="unit of out")
    maximum = Property("array", [], "upper end per element", unit="unit of out")

    parameters = ("minimum", "maximum")

    def check_parameters(self) -> None:
        bad = np.flatnonzero(self.minimum > self.maximum)
        self.require(bad.size == 0,
                     f"{self.name}: property minimum exceeds maximum at element(s) {bad.tolist()}: "
                     f"minimum {self.minimum.tolist()}, maximum {self.maximum.tolist()}")

    def draw(self) -> np.ndarray:
        return self.rng.uniform(self.minimum, self.maximum)
