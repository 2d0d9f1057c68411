"""SOURCES::GaussianRandomNumber: normal noise, repeatable."""
from __future__ import annotations

import numpy as np

from deployer.core import Property, component

from .random_number import RandomNumber


@component("SOURCES::GaussianRandomNumber")
class GaussianRandomNumber(RandomNumber):
    """Independent normal samples per element, every period (white noise for FRFs).

    Seeded at start like ``SOURCES::UniformRandomNumber``: from ``seed`` if >= 0, else from
    the run seed (the deployer's ``--seed``) and the component name. Start fails unless
    ``mean`` and ``standard_deviation`` have ``vector_size`` finite entries, deviations
    >= 0; a write while running that breaks this is refused (the old value stays).
    """

    mean = Property("array", [], "mean per element", unit="unit of out", size="vector_size")
    standard_deviation = Property("array", [], "standard deviation per element, >= 0",
                                  unit="unit of out", size="vector_size", min=0.0)

    def draw(self) -> np.ndarray:
        return self.rng.normal(self.mean, self.standard_deviation)
