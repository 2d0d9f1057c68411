"""MATH::Saturation: element-wise clamp."""
from __future__ import annotations

import numpy as np

from deployer.core import Input, Output, Property, component

from ._support import ordered
from .elementwise import Elementwise

_LOWER_RULE, _UPPER_RULE = ordered("lower", "upper")


@component("MATH::Saturation")
class Saturation(Elementwise):
    """Clamp each element of a vector to ``[lower, upper]``.

    Start fails unless ``lower`` and ``upper`` have ``vector_size`` entries, none NaN
    (``-inf``/``inf``: no bound on that side) and ``lower <= upper``; a write while running
    that breaks this is refused (to move both bounds past each other, write the widening
    one first). A NaN element of ``in`` gives NaN in ``out``: a clamp would hide it.
    """

    vector_size = Property("int", 1, "number of elements", min=1, structural=True)
    lower = Property("array", [], "lower bound per element (vector_size entries; -inf: none)",
                     unit="unit of in", size="vector_size", finite=False, check=_LOWER_RULE)
    upper = Property("array", [], "upper bound per element (vector_size entries; inf: none)",
                     unit="unit of in", size="vector_size", finite=False, check=_UPPER_RULE)

    in_ = Input("doubles", name="in", event=True, size="vector_size", doc="signal")
    out = Output("doubles", size="vector_size", doc="min(max(in, lower), upper)")

    def apply(self, x: np.ndarray) -> np.ndarray:
        return np.minimum(np.maximum(x, self.lower), self.upper)
