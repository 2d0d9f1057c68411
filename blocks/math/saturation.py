"""MATH::Saturation: element-wise clamp."""
from __future__ import annotations

import logging

import numpy as np

from deployer.core import Input, Output, Property, component

from ._support import size_error
from .elementwise import Elementwise


@component("MATH::Saturation")
class Saturation(Elementwise):
    """Clamp each element of a vector to ``[lower, upper]``."""

    vector_size = Property("int", 1, "number of elements")
    lower = Property("array", [], "lower bound per element (vector_size entries; -inf: none)",
                     unit="unit of in", finite=False)
    upper = Property("array", [], "upper bound per element (vector_size entries; inf: none)",
                     unit="unit of in", finite=False)

    in_ = Input("doubles", name="in", event=True, size="vector_size", doc="signal")
    out = Output("doubles", size="vector_size", doc="min(max(in, lower), upper)")

    def start_hook(self) -> bool:
        n = self.vector_size
        for prop in ("lower", "upper"):
            value = getattr(self, prop)
            self.require(len(value) == n, size_error(self, prop, value, n, "vector_size"))
            # +-inf is a legitimate "no bound on this side"; NaN is a mistake
            self.require(not np.any(np.isnan(value)),
                         f"{self.name}: property {prop} holds NaN: {value.tolist()}")
        bad = np.flatnonzero(self.lower > self.upper)
        self.require(bad.size == 0,
                     f"{self.name}: property lower exceeds upper at element(s) {bad.tolist()}: "
                     f"lower {self.lower.tolist()}, upper {self.upper.tolist()}")
        return super().start_hook()

    def apply(self, x: np.ndarray) -> np.ndarray | None:
        if not len(self.lower) == len(self.upper) == self.vector_size:  # changed while running
            self.report_once("bounds", "lower/upper no longer have vector_size "
                             f"({self.vector_size}) entries: sample skipped", logging.ERROR)
            return None
        return np.minimum(np.maximum(x, self.lower), self.upper)
