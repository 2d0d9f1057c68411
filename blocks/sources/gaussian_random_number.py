"""SOURCES::GaussianRandomNumber: normal noise, repeatable."""
from __future__ import annotations

import numpy as np

from deployer.core import Property, component

from .random_number import RandomNumber


@component("SOURCES::GaussianRandomNumber")
class GaussianRandomNumber(RandomNumber):
    """Independent normal samples per element, every period (white noise for FRFs).

    Seeded at start like ``SOURCES::UniformRandomNumber``: from ``seed`` if >= 0, else from
    the run seed (the deployer's ``--seed``) and the component name.
    """

    mean = Property("array", [], "mean per element", unit="unit of out")
    standard_deviation = Property("array", [], "standard deviation per element, >= 0", unit="unit of out")

    parameters = ("mean", "standard_deviation")

    def check_parameters(self) -> None:
        self.require(bool(np.all(self.standard_deviation >= 0)),
                     f"{self.name}: property standard_deviation must be >= 0, "
                     f"got {self.standard_deviation.tolist()}")

    def draw(self) -> np.ndarray:
        return self.rng.normal(self.mean, self.standard_deviation)
