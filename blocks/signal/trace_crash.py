"""Signal::TraceCrash: a black box of the last samples of its inputs, written at stop."""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from deployer.core import InputPort, LifecycleError, NewData, Property, TaskContext, component
from deployer.core.files import output_path
from deployer.core.samples import conform

from .sizes import trace_filename, vector_sizes

log = logging.getLogger("deployer")

#: What a row holds in each column of an input without new data, and in unwritten rows.
NO_DATA = -1.0
#: The format of every number in the file, a C printf format as the interface page gives it.
NUMBER = "% .6e"


@component("Signal::TraceCrash")
class TraceCrash(TaskContext):
    """Keep the last ``buffersize`` samples of ``in1..inN`` and write them to ``filename``
    when stopped (TU/e ``Signal::TraceCrash``): the black box of a crash.

    Ports (made at configure): event ``in1``, data ports ``in2`` .. ``inN`` (doubles), one
    per entry of ``vector_sizes``. The first update after a start reads every input and
    stores nothing, so a sample left waiting from before the start is not taken for new
    data. Every later update stores one row: each input's new sample, or -1 in each of its
    columns when it has no new data. The rows form a ring of the last ``buffersize``;
    rows not written since the start hold -1.

    Stop writes ``filename``, tab-separated: a header ``Time`` then ``inK[j]`` for every
    column (K from 1 as the ports, j from 0), then all ``buffersize`` rows oldest first
    (unwritten rows, if any, first; the newest row last), the time column ``0, Ts, 2 Ts,
    ...``, every number as ``% .6e``. Each stop rewrites the file and each start begins a
    new black box: a part restarted after a trip and stopped again replaces the file of
    the trip. A component that enters Exception while running writes it too.

    A sample of another size than its ``vector_sizes`` entry is stored with the missing
    elements read as 0 and the extra ones ignored, reported once per port until the next
    start; NaN and inf are stored as they came. When the folder of ``filename`` does not
    exist (a robot's ``/home/<user>/ros/data/`` on another machine) the file is written in
    the working folder under its own name, and the component says where. When writing
    fails, an error names the file and the reason.
    """

    vector_sizes = vector_sizes([])
    buffersize = Property("int", 16384, "number of rows kept: the last ones before stop", min=1)
    filename = trace_filename("data.txt", "file written at stop (tab-separated text)")
    Ts = Property("double", 0.001, "time step between rows in the file's Time column", unit="s",
                  positive=True)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.inputs: list[InputPort] = []
        self._sizes: list[int] = []
        #: per input: its port, its ring (buffersize x size), a sample's shape, a row of -1
        self._slots: list[tuple[InputPort, np.ndarray, tuple[int], np.ndarray]] = []
        self._capacity = 0  # rows of each ring
        self._next = 0  # the ring row the next stored sample goes to (the oldest row)
        self._first = True

    # -- lifecycle -----------------------------------------------------------------------
    def configure_hook(self) -> bool:
        self.check_properties()   # the real scripts set everything before configure
        self._make_inputs([int(s) for s in self.vector_sizes])
        self._allocate()
        return True

    def start_hook(self) -> bool:
        self._allocate()
        for _, ring, _, _ in self._slots:
            ring.fill(NO_DATA)
        self._next = 0
        self._first = True
        return True

    def update_hook(self) -> None:
        if self._first:  # consume what waited from before the start, store nothing
            self._first = False
            for port in self.inputs:
                port.read()
            return
        i = self._next
        # one ring per input, a row of -1 at hand: a row assignment each, the cheapest
        # numpy store (a scalar fill or a slice of a wide row costs up to three times more)
        for port, ring, shape, none in self._slots:
            status, x = port.read()
            if status != NewData:
                ring[i] = none
            else:
                ring[i] = conform(self, port.name, x, shape[0])
        i += 1
        self._next = 0 if i == self._capacity else i

    def stop_hook(self) -> None:
        self.write(output_path(self, self.filename))

    # -- the black box -------------------------------------------------------------------
    def rows(self) -> np.ndarray:
        """The ring's ``buffersize`` rows, oldest first (a copy): -1 in unwritten rows and in
        the columns of an input that had no new data."""
        if not self._slots:  # not configured
            return np.empty((0, 0))
        i = self._next
        return np.hstack([np.concatenate([ring[i:], ring[:i]]) for _, ring, _, _ in self._slots])

    @property
    def capacity(self) -> int:
        """The number of rows of the ring (``buffersize`` at the last configure or start)."""
        return self._capacity

    def header(self) -> list[str]:
        """The file's column names: ``Time`` then ``inK[j]`` for every column."""
        return ["Time"] + [f"{port.name}[{j}]" for port, size in zip(self.inputs, self._sizes)
                           for j in range(size)]

    def write(self, path: Path) -> bool:
        """Write the black box to ``path``; False (and an error naming the file and the
        reason) when that fails."""
        table = self.rows()
        times = np.arange(len(table)) * self.Ts
        line = "\t".join([NUMBER] * (table.shape[1] + 1)) + "\n"
        try:
            with open(path, "w", encoding="ascii") as f:
                f.write("\t".join(self.header()) + "\n")
                f.writelines(line % (t, *row) for t, row in zip(times.tolist(), table.tolist()))
        except OSError as exc:
            why = f"could not write its black box ({len(table)} rows) to {path}: {exc.strerror or exc}"
            if self.engine is not None:   # a failure of the run: it is summed up, exit status 1
                self.engine.report_failure(self, why)
            else:
                log.error("%s: %s", self.name, why)
            return False
        log.info("%s: wrote its black box (%d rows) to %s", self.name, len(table), path)
        return True

    # -- helpers -------------------------------------------------------------------------
    def _make_inputs(self, sizes: list[int]) -> None:
        """``in1`` (event) .. ``inN``; a port kept with its size keeps its connections."""
        self._sizes, self._slots, self._capacity = sizes, [], 0
        self.inputs = [self.add_input(f"in{k + 1}", "doubles", event=(k == 0), size=size,
                                      doc=f"traced vector {k + 1}" + ("; new data triggers an update" if k == 0 else ""))
                       for k, size in enumerate(sizes)]

    def _allocate(self) -> None:
        """The rings for the current ``buffersize`` (new ones only when it changed)."""
        rows = self.buffersize              # >= 1: the core checked the declaration
        if self._capacity == rows:
            return
        self._slots, self._capacity = [], 0  # the old rings go before the new ones are made
        try:
            self._slots = [(port, np.full((rows, n), NO_DATA), (n,), np.full(n, NO_DATA))
                           for port, n in zip(self.inputs, self._sizes)]
        except MemoryError:
            width = sum(self._sizes)
            raise LifecycleError(f"{self.name}: property buffersize {rows} needs "
                                 f"{rows * width * 8 / 2**30:.1f} GiB for {width} columns, "
                                 "more than this machine has") from None
        self._capacity = rows
        self._next = 0
