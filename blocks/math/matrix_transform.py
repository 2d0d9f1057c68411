"""MATH::MatrixTransform: out = M in, with the rows of M as properties."""
from __future__ import annotations

import logging
import operator

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component

from ._support import DynamicInterface, checked_vector, size_problem


@component("MATH::MatrixTransform")
class MatrixTransform(TaskContext):
    """Multiply a vector by an ``Nrows`` x ``Ncolumns`` matrix: ``out = M @ in``.

    The rows are the properties ``function1`` .. ``functionNrows`` (each ``Ncolumns``
    doubles), which exist after configure; scripts set them between configure and start.
    """

    Nrows = Property("int", 1, "rows of the matrix = size of out")
    Ncolumns = Property("int", 1, "columns of the matrix = size of in")

    in_ = Input("doubles", name="in", event=True, size="Ncolumns", doc="input vector")
    out = Output("doubles", size="Nrows", doc="M @ in")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.dynamic = DynamicInterface(self)
        self.matrix = np.zeros((0, 0))
        self._dot = None

    def configure_hook(self) -> bool:
        self.require(self.Nrows >= 1, f"{self.name}: property Nrows must be at least 1, got {self.Nrows}")
        self.require(self.Ncolumns >= 1,
                     f"{self.name}: property Ncolumns must be at least 1, got {self.Ncolumns}")
        self.dynamic.begin()
        for i in range(1, self.Nrows + 1):
            self.dynamic.property(f"function{i}", "array", [],
                                  f"row {i} of the matrix (Ncolumns entries)", unit="out unit / in unit")
        self.dynamic.end()
        return True

    def _rows(self) -> list[np.ndarray]:
        return [getattr(self, f"function{i}") for i in range(1, self.Nrows + 1)]

    def _bad_row(self, rows: list[np.ndarray]) -> str:
        for i, row in enumerate(rows, start=1):
            if len(row) != self.Ncolumns:
                return size_problem(f"function{i}", row, self.Ncolumns, "Ncolumns")
        return ""

    def start_hook(self) -> bool:
        rows = self._rows()
        bad = self._bad_row(rows)
        self.require(not bad, f"{self.name}: {bad}")
        self._use(rows)
        return True

    def _use(self, rows: list[np.ndarray]) -> None:
        self.matrix = np.vstack(rows)
        # With more than one row and column, ndarray.dot makes the same BLAS call as @
        # (cblas_dgemv, row-major no-trans there, column-major trans here: one call in
        # the library), so the same bits, at half the call overhead (the bus plants use it
        # likewise). A row or column vector takes other paths in dot (ddot, a scalar
        # product): those shapes keep @.
        self._dot = self.matrix.dot if min(self.matrix.shape) > 1 else None
        # a property write stores a new array, so identity tells whether a row changed
        self._row_refs = tuple(rows)
        self._row_names = [f"function{i}" for i in range(1, len(rows) + 1)]
        self._row_getter = operator.attrgetter(*self._row_names)  # all rows in one call

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status != NewData:
            return
        x = checked_vector(self, "in", x, self.Ncolumns)
        if x is None:
            return
        if len(self._row_names) == self.Nrows:
            rows = self._row_getter(self)
            rows = rows if len(self._row_names) > 1 else (rows,)  # attrgetter of one name: the row
        else:
            rows = self._rows()
        if len(rows) != len(self._row_refs) or not all(map(operator.is_, rows, self._row_refs)):
            # a script changed a row while running
            bad = self._bad_row(rows)
            if bad:
                self.report_once("rows", bad + ": keeping the previous matrix", logging.ERROR)
            else:
                self._use(rows)
        # x contiguous: the same gemv arguments both ways (a strided x may make @ skip BLAS)
        self.out.write(self._dot(x) if self._dot is not None and x.flags.c_contiguous
                       else self.matrix @ x)

    def cleanup_hook(self) -> None:
        self.dynamic.clear()
