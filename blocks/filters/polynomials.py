"""FILTERS::Polynomials: a polynomial of its own order per element."""
from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from deployer.core import Input, Output, Property, component
from deployer.core.kernel import Kernel, KernelComponent
from deployer.core.samples import conform, report_nonfinite
from deployer.core.types import entries, shown



def _coefficient_count(i: int) -> Callable[[Any, np.ndarray], str | None]:
    """Rule of ``coefficients<i+1>``: orders[i] + 1 entries."""
    def check(comp: Any, value: np.ndarray) -> str | None:
        want = comp.orders[i] + 1
        if len(value) == want:
            return None
        return f"has {entries(len(value))} ({shown(value)}), orders[{i}] + 1 is {want}"
    return check


@component("FILTERS::Polynomials")
class Polynomials(KernelComponent):
    """Evaluate out[i] = sum_k coefficients<i+1>[k] * in[i]^k (ascending powers).

    The properties ``coefficients1..N`` (N = vector_size, each orders[i] + 1 finite
    entries) exist after configure; start checks them, and a write while running is
    checked the same way and used from the next sample. SERGIO turns its motor
    thermistor voltage into degrees with (128.1, -36.73, 1.465); its script writes
    ``orders = ints(2)``: one polynomial, of order 2.

    Bad data: ``in`` follows the library's rule for sizes (missing elements read as 0,
    extra ones are ignored, reported once); NaN stays NaN through the polynomial (and
    inf gives inf or NaN), reported once, so a safety downstream (the motor
    temperature check) sees it. The maths is a compiled step (docs/writing-components.md,
    "A compiled step").
    """

    vector_size = Property("int", 1, "number of elements, one polynomial each", unit="-", min=1,
                           structural=True)
    orders = Property("ints", [], "order (highest power) of each element's polynomial", unit="-",
                      size="vector_size", min=0, structural=True)

    in_ = Input("doubles", name="in", event=True, size="vector_size", doc="x per element")
    out = Output("doubles", size="vector_size", doc="p_i(x_i) per element (NaN stays NaN)")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.c = np.zeros((1, 1))
        self.rows: list[list[float]] = [[0.0]]
        self.made: list[str] = []
        self._source: list[np.ndarray] = []  # the coefficient arrays self.rows was built from

    def configure_hook(self) -> bool:
        # the core keeps a reconfigure's values and removes what is not declared again
        names = [f"coefficients{i + 1}" for i in range(self.vector_size)]
        for i, name in enumerate(names):
            self.add_property(name, "array", [], f"coefficients of element {i + 1}'s polynomial, "
                              f"ascending powers ({self.orders[i] + 1} entries)", unit="out/in^k",
                              check=_coefficient_count(i))
        self.made = names
        return True

    def start_hook(self) -> bool:
        self._build()  # the core has checked the coefficients' rules
        return True

    def _build(self) -> None:
        self._source = [getattr(self, name) for name in self.made]
        c = np.zeros((len(self.made), max(self.orders, default=0) + 1))
        for i, v in enumerate(self._source):
            c[i, :len(v)] = v
        self.c = c
        self.rows = c.tolist()
        self._table = np.concatenate([[float(c.shape[1])], c.ravel()])

    # the number of columns, then the coefficients row by row (zero-padded to it)
    kernel = Kernel(params=("table",))

    @property
    def table(self) -> np.ndarray:
        for name, v in zip(self.made, self._source):
            if getattr(self, name) is not v:  # written while running (and checked): use it
                self._build()
                break
        return self._table

    @staticmethod
    def step_kernel(p, x, flow, u, out):  # type: ignore[no-untyped-def]
        """Horner over every column (a lower order's zero padding included, as numpy did
        it on the whole array): the same operations, its bits. Status 1: an input that
        is not finite."""
        if flow[0] != 2:
            flow[1] = 0
            return 0
        w = int(p[0])
        code = 0
        for i in range(out.size):
            xi = u[i]
            if not math.isfinite(xi):
                code = 1
            row = 1 + i * w
            y = p[row + w - 1]
            for k in range(w - 2, -1, -1):
                y = y * xi + p[row + k]
            out[i] = y
        return code

    def on_status(self, code: int) -> None:
        xs = conform(self, "in", self.in_.last, len(self.rows)).tolist()
        report_nonfinite(self, "in", xs, "that element's output is not finite either")

    def cleanup_hook(self) -> None:
        self.made = []            # the core removes the properties themselves
