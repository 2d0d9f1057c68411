"""Elementwise: the common body of the memoryless element-wise maps (deadzone, saturation)."""
from __future__ import annotations

import numpy as np

from deployer.core import InputPort, NewData, OutputPort, TaskContext
from deployer.core.samples import conform


class Elementwise(TaskContext):
    """``out = f(in)`` element by element, for every new sample on the event input ``in``.

    Each subclass declares its whole interface (``vector_size``, its parameters with their
    rules, the event input ``in`` and ``out``, all of ``vector_size`` elements) and computes
    ``f`` in ``apply``. Every sample gives an output: sizes follow the library's rule
    (deployer/core/samples.py) and ``f`` carries NaN to ``out``.
    """

    vector_size: int
    in_: InputPort
    out: OutputPort

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status == NewData:
            self.out.write(self.apply(conform(self, "in", x, self.vector_size)))

    def apply(self, x: np.ndarray) -> np.ndarray:
        """``f(x)``, NaN where ``x`` is NaN."""
        raise NotImplementedError
