"""MATH::MatrixTransform: out = M in, with the rows of M as properties."""
from __future__ import annotations

import operator

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.samples import conform



@component("MATH::MatrixTransform")
class MatrixTransform(TaskContext):
    """Multiply a vector by an ``Nrows`` x ``Ncolumns`` matrix: ``out = M @ in``.

    The rows are the properties ``function1`` .. ``functionNrows`` (each ``Ncolumns``
    finite doubles), which exist after configure; scripts set them between configure and
    start, and start fails unless every row is valid. A row written while running takes
    effect from the next sample; a bad one is refused and the old row kept.

    Bad data: the size of ``in`` follows the library's rule (missing elements read as 0,
    extra ones are ignored, reported once: deployer/core/samples.py); a NaN element of
    ``in`` makes every element of ``out`` NaN (``0 * NaN`` is NaN: no zero in a row hides it).
    """

    Nrows = Property("int", 1, "rows of the matrix = size of out", min=1, structural=True)
    Ncolumns = Property("int", 1, "columns of the matrix = size of in", min=1, structural=True)

    in_ = Input("doubles", name="in", event=True, size="Ncolumns", doc="input vector")
    out = Output("doubles", size="Nrows", doc="M @ in")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.matrix = np.zeros((0, 0))
        self._dot = None

    def configure_hook(self) -> bool:
        for i in range(1, self.Nrows + 1):
            self.add_property(f"function{i}", "array", [], f"row {i} of the matrix (Ncolumns "
                                  "entries)", unit="out unit / in unit", size="Ncolumns")
        self._row_names = [f"function{i}" for i in range(1, self.Nrows + 1)]
        self._row_getter = operator.attrgetter(*self._row_names)  # all rows in one call
        return True

    def _rows(self) -> tuple[np.ndarray, ...]:
        rows = self._row_getter(self)
        return rows if len(self._row_names) > 1 else (rows,)  # attrgetter of one name: the row

    def start_hook(self) -> bool:
        self._use(self._rows())  # the core checked every row before this hook
        return True

    def _use(self, rows: tuple[np.ndarray, ...]) -> None:
        self.matrix = np.vstack(rows)
        # With more than one row and column, ndarray.dot makes the same BLAS call as @
        # (cblas_dgemv, row-major no-trans there, column-major trans here: one call in
        # the library), so the same bits, at half the call overhead (the bus plants use it
        # likewise). A row or column vector takes other paths in dot (ddot, a scalar
        # product): those shapes keep @.
        self._dot = self.matrix.dot if min(self.matrix.shape) > 1 else None
        # a property write stores a new array, so identity tells whether a row changed
        self._row_refs = rows

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status != NewData:
            return
        x = conform(self, "in", x, self.Ncolumns)
        rows = self._rows()
        if not all(map(operator.is_, rows, self._row_refs)):
            self._use(rows)  # a script wrote a row while running (the core validated it)
        # x contiguous: the same gemv arguments both ways (a strided x may make @ skip BLAS)
        self.out.write(self._dot(x) if self._dot is not None and x.flags.c_contiguous
                       else self.matrix @ x)
