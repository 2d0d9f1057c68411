"""SOURCES::UniformRandomNumber: uniform noise, repeatable."""
from __future__ import annotations

import numpy as np

from deployer.core import Output, Property, TaskContext, component

from blocks.math._support import Complaints, size_error

from .seeding import rng_for, run_seed_of


@component("SOURCES::UniformRandomNumber")
class UniformRandomNumber(TaskContext):
    """Independent uniform samples in ``[minimum, maximum)`` per element, every period.

    The stream is seeded at start, from ``seed`` if >= 0, else from the run seed (the
    engine's, which the deployer's ``--seed`` sets) and the component name: every run with
    the same seeds is identical, and two sources never share a stream.
    """

    vector_size = Property("int", 1, "number of elements")
    minimum = Property("array", [], "lower end per element", unit="unit of out")
    maximum = Property("array", [], "upper end per element", unit="unit of out")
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
        for prop in ("minimum", "maximum"):
            value = getattr(self, prop)
            self.require(len(value) == n, size_error(self, prop, value, n, "vector_size"))
            self.require(bool(np.all(np.isfinite(value))),
                         f"{self.name}: property {prop} must be finite, got {value.tolist()}")
        bad = np.flatnonzero(self.minimum > self.maximum)
        self.require(bad.size == 0,
                     f"{self.name}: property minimum exceeds maximum at element(s) {bad.tolist()}: "
                     f"minimum {self.minimum.tolist()}, maximum {self.maximum.tolist()}")
        self.rng = rng_for(self.name, self.seed, run_seed_of(self))
        self.complaints.clear()
        return True

    def update_hook(self) -> None:
        if not len(self.minimum) == len(self.maximum) == self.vector_size:
            self.complaints.once("sizes", "minimum/maximum no longer have "
                                 f"vector_size ({self.vector_size}) entries: output held")
            return
        self.out.write(self.rng.uniform(self.minimum, self.maximum))
