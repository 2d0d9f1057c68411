"""MATH::Deadzone: zero inside a band, shifted outside."""
from __future__ import annotations

import logging

import numpy as np

from deployer.core import Input, Output, Property, component

from ._support import size_error, size_problem
from .elementwise import Elementwise


@component("MATH::Deadzone")
class Deadzone(Elementwise):
    """Zero within ``+-width``, shifted towards zero by ``width`` outside (continuous).

    ``out = 0`` for ``|in| <= width``, ``out = in - sign(in) * width`` otherwise, so the
    output has no jump at the band edge (the convention of Simulink's Dead Zone block).
    """

    vector_size = Property("int", 1, "number of elements")
    width = Property("array", [], "half-width of the dead band per element, >= 0 "
                     "(vector_size entries)", unit="unit of in")

    in_ = Input("doubles", name="in", event=True, size="vector_size", doc="signal")
    out = Output("doubles", size="vector_size", doc="in with the band +-width removed")

    def start_hook(self) -> bool:
        n = self.vector_size
        self.require(len(self.width) == n, size_error(self, "width", self.width, n, "vector_size"))
        self.require(bool(np.all(np.isfinite(self.width)) and np.all(self.width >= 0)),
                     f"{self.name}: property width must be finite and >= 0, got {self.width.tolist()}")
        return super().start_hook()

    def apply(self, x: np.ndarray) -> np.ndarray | None:
        if len(self.width) != self.vector_size:  # changed while running
            self.report_once("width", size_problem("width", self.width, self.vector_size,
                                                   "vector_size") + ": sample skipped", logging.ERROR)
            return None
        return np.sign(x) * np.maximum(np.abs(x) - self.width, 0.0)
