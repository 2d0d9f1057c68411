"""RandomNumber: the common body of the random sources (uniform and normal noise)."""
from __future__ import annotations

import logging
from typing import ClassVar

import numpy as np

from deployer.core import Output, Property, TaskContext

from blocks.math._support import size_error

from .seeding import rng_for, run_seed_of


class RandomNumber(TaskContext):
    """Independent random samples per element, every period, from a stream seeded at start.

    Subclasses declare the two array properties of their distribution (``vector_size``
    entries each, named in ``parameters``), refuse values the distribution cannot take in
    ``check_parameters`` and draw one sample per element in ``draw``. The stream is seeded
    at start, from ``seed`` if >= 0, else from the run seed and the component name
    (``blocks/sources/seeding.py``).
    """

    vector_size = Property("int", 1, "number of elements")
    seed = Property("int", -1, "random seed; -1: derived from the run seed (--seed) and the component name")

    out = Output("doubles", size="vector_size", doc="the samples")

    #: The two array properties that parameterise the draw, in the order of the messages.
    parameters: ClassVar[tuple[str, str]]

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.rng = rng_for(name, -1)

    def configure_hook(self) -> bool:
        self.require(self.vector_size >= 1,
                     f"{self.name}: property vector_size must be at least 1, got {self.vector_size}")
        return True

    def start_hook(self) -> bool:
        n = self.vector_size
        self.require(self.seed >= -1, f"{self.name}: property seed must be >= 0 (or -1: derived), "
                     f"got {self.seed}")
        for prop in self.parameters:
            value = getattr(self, prop)
            self.require(len(value) == n, size_error(self, prop, value, n, "vector_size"))
            self.require(bool(np.all(np.isfinite(value))),
                         f"{self.name}: property {prop} must be finite, got {value.tolist()}")
        self.check_parameters()
        self.rng = rng_for(self.name, self.seed, run_seed_of(self))
        return True

    def check_parameters(self) -> None:
        """Refuse (``self.require``) parameters the distribution cannot take; sizes and
        finiteness are checked already."""

    def update_hook(self) -> None:
        first, second = self.parameters
        if not len(getattr(self, first)) == len(getattr(self, second)) == self.vector_size:
            self.report_once("sizes", f"{first}/{second} no longer have "
                             f"vector_size ({self.vector_size}) entries: output held", logging.ERROR)
            return
        self.out.write(self.draw())

    def draw(self) -> np.ndarray:
        """One sample per element from ``self.rng``."""
        raise NotImplementedError
