"""SOURCES::GaussianRandomNumber: normal noise, repeatable."""
from __future__ import annotations

import numpy as np

from deployer.core import Output, Property, TaskContext, component

from blocks.math._support import Complaints, size_error

from .seeding import rng_for, run_seed_of


@component("SOURCES::GaussianRandomNumber")
class GaussianRandomNumber(TaskContext):
    """Independent normal samples per element, every period (white noise for FRFs).

    Seeded at start like ``SOURCES::UniformRandomNumber``: from ``seed`` if >= 0, else from
    the run seed (the deployer's ``--seed``) and the component name.
    """

    vector_size = Property("int", 1, "number of elements")
    mean = Property("array", [], "mean per element", unit="unit of out")
    standard_deviation = Property("array", [], "standard deviation per element, >= 0", unit="unit of out")
    seed = Property("int", -1, "random seed; -1: derived from the run seed (--seed) and the component name")

    out = Output("doubles", size="vector_size", doc="the samples")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.rng = rng_for(name, -1)
        self.complaints = Complaints(self)

    def configure_hook(self) -> bool:
        self.require(self.vector_size >= 1,
                     f"{self.name}: property vector_size must be at least 1, got {self.vector_size}")
        return True

    def start_hook(self) -> bool:
        n = self.vector_size
        self.require(self.seed >= -1, f"{self.name}: property seed must be >= 0 (or -1: derived), "
                     f"got {self.seed}")
        for prop in ("mean", "standard_deviation"):
            value = getattr(self, prop)
            self.require(len(value) == n, size_error(self, prop, value, n, "vector_size"))
            self.require(bool(np.all(np.isfinite(value))),
                         f"{self.name}: property {prop} must be finite, got {value.tolist()}")
        self.require(bool(np.all(self.standard_deviation >= 0)),
                     f"{self.name}: property standard_deviation must be >= 0, "
                     f"got {self.standard_deviation.tolist()}")
        self.rng = rng_for(self.name, self.seed, run_seed_of(self))
        self.complaints.clear()
        return True

    def update_hook(self) -> None:
        if not len(self.mean) == len(self.standard_deviation) == self.vector_size:
            self.complaints.once("sizes", "mean/standard_deviation no longer have "
                                 f"vector_size ({self.vector_size}) entries: output held")
            return
        self.out.write(self.rng.normal(self.mean, self.standard_deviation))
