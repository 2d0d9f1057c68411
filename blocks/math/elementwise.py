"""Elementwise: the common body of the memoryless element-wise maps (deadzone, saturation)."""
from __future__ import annotations

import numpy as np

from deployer.core import InputPort, NewData, OutputPort, TaskContext

from ._support import checked_vector


class Elementwise(TaskContext):
    """``out = f(in)`` element by element, for every new sample on the event input ``in``.

    Each subclass declares its whole interface (``vector_size``, its parameters, the
    event input ``in`` and ``out``, all of ``vector_size`` elements), checks the parameters
    in ``start_hook`` and computes ``f`` in ``apply``. A sample of the wrong size or with
    NaN/inf is skipped (reported once per start).
    """

    vector_size: int
    in_: InputPort
    out: OutputPort

    def configure_hook(self) -> bool:
        self.require(self.vector_size >= 1,
                     f"{self.name}: property vector_size must be at least 1, got {self.vector_size}")
        return True

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status == NewData:
            x = checked_vector(self, "in", x, self.vector_size)
            if x is None:
                return
            y = self.apply(x)
            if y is not None:
                self.out.write(y)

    def apply(self, x: np.ndarray) -> np.ndarray | None:
        """``f(x)`` for a checked sample, or None to skip it (the subclass says why, once)."""
        raise NotImplementedError
