"""MATH::MatrixTransform: out = M in, with the rows of M as properties."""
from __future__ import annotations

import operator

import numpy as np

from deployer.core import Input, Output, Property, component
from deployer.core.kernel import Kernel, KernelComponent


@component("MATH::MatrixTransform")
class MatrixTransform(KernelComponent):
    """Multiply a vector by an ``Nrows`` x ``Ncolumns`` matrix: ``out = M @ in``.

    The rows are the properties ``function1`` .. ``functionNrows`` (each ``Ncolumns``
    finite doubles), which exist after configure; scripts set them between configure and
    start, and start fails unless every row is valid. A row written while running takes
    effect from the next sample; a bad one is refused and the old row kept.

    Bad data: the size of ``in`` follows the library's rule (missing elements read as 0,
    extra ones are ignored, reported once: deployer/core/samples.py); a NaN element of
    ``in`` makes every element of ``out`` NaN (``0 * NaN`` is NaN: no zero in a row hides it).
    Its maths is a compiled step (docs/writing-components.md, "A compiled step").
    """

    Nrows = Property("int", 1, "rows of the matrix = size of out", min=1, structural=True)
    Ncolumns = Property("int", 1, "columns of the matrix = size of in", min=1, structural=True)

    in_ = Input("doubles", name="in", event=True, size="Ncolumns", doc="input vector")
    out = Output("doubles", size="Nrows", doc="M @ in")

    kernel = Kernel(params=("entries",))

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.matrix = np.zeros((0, 0))
        self._entries = np.zeros(0)
        self._row_refs: tuple[np.ndarray, ...] = ()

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
        self._entries = self.matrix.ravel()
        # a property write stores a new array, so identity tells whether a row changed
        self._row_refs = rows

    @property
    def entries(self) -> np.ndarray:
        """The matrix, row by row: the step's parameters."""
        rows = self._rows()
        if not all(map(operator.is_, rows, self._row_refs)):
            self._use(rows)  # a script wrote a row while running (the core validated it)
        return self._entries

    @staticmethod
    def step_kernel(p, x, flow, u, out):  # type: ignore[no-untyped-def]
        if flow[0] != 2:          # only a new sample is transformed and written
            flow[1] = 0
            return 0
        # matmul, as the interpreted mode always did: its bits (numba's is BLAS's gemv too)
        out[:] = p[:out.size * u.size].reshape((out.size, u.size)) @ u
        return 0
