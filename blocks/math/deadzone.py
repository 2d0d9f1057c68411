"""MATH::Deadzone: zero inside a band, shifted outside."""
from __future__ import annotations

import numpy as np

from deployer.core import Input, Output, Property, component

from .elementwise import Elementwise


@component("MATH::Deadzone")
class Deadzone(Elementwise):
    """Zero within ``+-width``, shifted towards zero by ``width`` outside (continuous).

    ``out = 0`` for ``|in| <= width``, ``out = in - sign(in) * width`` otherwise, so the
    output has no jump at the band edge (the convention of Simulink's Dead Zone block).
    Start fails unless ``width`` has ``vector_size`` finite entries >= 0. A NaN element
    of ``in`` gives NaN in ``out``.
    """

    vector_size = Property("int", 1, "number of elements", min=1, structural=True)
    width = Property("array", [], "half-width of the dead band per element, >= 0 "
                     "(vector_size entries)", unit="unit of in", size="vector_size", min=0.0)

    in_ = Input("doubles", name="in", event=True, size="vector_size", doc="signal")
    out = Output("doubles", size="vector_size", doc="in with the band +-width removed")

    def apply(self, x: np.ndarray) -> np.ndarray:
        return np.sign(x) * np.maximum(np.abs(x) - self.width, 0.0)
