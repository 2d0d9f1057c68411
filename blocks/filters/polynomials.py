"""FILTERS::Polynomials: a polynomial of its own order per element."""
from __future__ import annotations

import math

import numpy as np

from deployer.core import Input, NewData, Output, Property, component, TaskContext

from . import checks


@component("FILTERS::Polynomials")
class Polynomials(TaskContext):
    """Evaluate out[i] = sum_k coefficients<i+1>[k] * in[i]^k (ascending powers).

    The properties ``coefficients1..N`` (N = vector_size, each orders[i] + 1 entries)
    exist after configure; start checks their sizes. SERGIO turns its motor thermistor
    voltage into degrees with (128.1, -36.73, 1.465).
    """

    vector_size = Property("int", 1, "number of elements, one polynomial each", unit="-")
    orders = Property("ints", [], "order (highest power) of each element's polynomial", unit="-")

    in_ = Input("doubles", name="in", event=True, size="vector_size", doc="x per element")
    out = Output("doubles", size="vector_size", doc="p_i(x_i) per element (NaN stays NaN)")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.c = np.zeros((1, 1))
        self.rows: list[list[float]] = [[0.0]]
        self.made: list[str] = []
        self.guard = checks.InputGuard(self)

    def configure_hook(self) -> bool:
        n = checks.vector_size(self)
        orders = list(self.orders)
        self.require(len(orders) == n, f"{self.name}: property orders has "
                                       f"{checks.entries(len(orders))} ({orders}), "
                                       f"vector_size is {n}")
        for i, k in enumerate(orders):
            self.require(k >= 0, f"{self.name}: property orders[{i}] = {k} must not be negative")
        names = [f"coefficients{i + 1}" for i in range(n)]
        for name in self.made:
            if name not in names:
                self.properties.pop(name, None)
        for i, name in enumerate(names):
            if name not in self.properties:  # a reconfigure keeps values already set
                self.add_property(name, "array", [], f"coefficients of element {i + 1}'s "
                                  f"polynomial, ascending powers ({orders[i] + 1} entries)",
                                  unit="out/in^k")
        self.made = names
        return True

    def start_hook(self) -> bool:
        n = len(self.made)
        c = np.zeros((n, max(self.orders, default=0) + 1))
        for i, name in enumerate(self.made):
            c[i, :self.orders[i] + 1] = checks.sized(self, name, self.orders[i] + 1,
                                                      f"orders[{i}] + 1")
        self.c = c
        self.rows = c.tolist()  # the coefficients as floats, for update_hook
        return True

    def update_hook(self) -> None:
        status, sample = self.in_.read()
        if status != NewData:
            return
        n = self.c.shape[0]
        x = self.guard.vector("in", sample, n)
        if x is None:
            self.out.write(np.full(n, np.nan))
            return
        xs = x.tolist()
        if not all(map(math.isfinite, xs)):
            self.guard.finite("in", x)  # NaN propagates through the polynomial by itself
        # Horner on floats, over every column of c (the zero padding of a lower order
        # included, as numpy did it on the whole array): the same operations, its bits
        ys = []
        for row, xi in zip(self.rows, xs):
            y = row[-1]
            for k in range(len(row) - 2, -1, -1):
                y = y * xi + row[k]
            ys.append(y)
        self.out.write(np.array(ys))

    def cleanup_hook(self) -> None:
        for name in self.made:
            self.properties.pop(name, None)
        self.made = []
