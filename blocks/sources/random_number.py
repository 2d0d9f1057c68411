"""RandomNumber: the common body of the random sources (uniform and normal noise)."""
from __future__ import annotations

import numpy as np

from deployer.core import Output, Property, TaskContext

from .seeding import rng_for, run_seed_of


class RandomNumber(TaskContext):
    """Independent random samples per element, every period, from a stream seeded at start.

    Subclasses declare the two array properties of their distribution (``vector_size``
    entries each, with the rules of the values the distribution can take) and draw one
    sample per element in ``draw``. The stream is seeded at start, from ``seed`` if >= 0,
    else from the run seed and the component name (``blocks/sources/seeding.py``).
    """

    vector_size = Property("int", 1, "number of elements", min=1, structural=True)
    seed = Property("int", -1, "random seed; -1: derived from the run seed (--seed) and the component name",
                    min=-1)

    out = Output("doubles", size="vector_size", doc="the samples")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.rng = rng_for(name, -1)

    def start_hook(self) -> bool:
        self.rng = rng_for(self.name, self.seed, run_seed_of(self))
        return True

    def update_hook(self) -> None:
        self.out.write(self.draw())

    def draw(self) -> np.ndarray:
        """One sample per element from ``self.rng``."""
        raise NotImplementedError
