"""Signal::Tracing: record vector inputs to a CSV file, streaming."""
from __future__ import annotations

import math
from typing import Any

from deployer.core import NewData, Property, TaskContext, component
from deployer.core.files import output_path
from deployer.core.recorder import CsvLog, port_sample
from deployer.core.samples import conform

from .sizes import trace_filename, vector_sizes


@component("Signal::Tracing")
class Tracing(TaskContext):
    """Record ``in1..inN`` every time ``in1`` receives data (TU/e ``Signal::Tracing``).

    Ours streams rows to ``filename`` as they come instead of holding ``buffersize``
    samples in memory until stop, so a failure or Ctrl-C loses nothing; ``buffersize``
    still bounds the number of rows (0: unbounded). Columns are named after the
    output port feeding each input (``Controller.jointErrors[0]``), time comes from
    the engine clock; an input reads NaN until it first writes (its columns are declared
    by ``vector_sizes``, so a late input keeps them). Stop pushes the rows to disk and keeps the file open: a start
    after it (a supervisor restarting the part after a safety trip) appends to the same
    file instead of overwriting the log of the trip; cleanup closes it, and the next
    start after a configure begins a new file. When the folder of ``filename`` does not
    exist, the file is written in the working folder under its own name, and the component
    says where.
    """

    vector_sizes = vector_sizes([1.0])
    buffersize = Property("double", 0.0, "maximum number of rows recorded (0: unbounded)", min=0.0)
    filename = trace_filename("tracing.csv", "CSV file written")
    Ts = Property("double", 0.001, "sampling time of the traced loop (kept for compatibility)", unit="s")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.log: CsvLog | None = None
        self.inputs: list = []
        self._sizes: list[int] = []

    def configure_hook(self) -> bool:
        self.check_properties()   # the real scripts set everything before configure
        self._sizes = [int(v) for v in self.vector_sizes]
        self.inputs = [self.add_input(f"in{i + 1}", "doubles", event=(i == 0), size=s)
                       for i, s in enumerate(self._sizes)]
        return True

    def start_hook(self) -> bool:
        path = output_path(self, self.filename)
        if self.log is not None and (self.log.path != path or self.log.closed):
            self.log.close()
            self.log = None
        if self.log is None:
            self.log = CsvLog(path)
            # the columns are declared: named after the port feeding each input, as many
            # as its vector_sizes entry says, whenever it writes
            self.log.set_columns([f"{self._source(p)}[{j}]" for p, n in zip(self.inputs, self._sizes)
                                  for j in range(n)])
        return True

    @staticmethod
    def _source(port: Any) -> str:
        return port.channels[0].output.full_name if port.channels else port.full_name

    def update_hook(self) -> None:
        status, _ = self.inputs[0].read()
        if status != NewData:
            return
        if self.buffersize > 0 and self.log.rows >= self.buffersize:
            return
        # a float per column: each input's latest sample by the library's size rule (NaN
        # until an input first writes), one join for the row
        row: list[float] = []
        for port, n in zip(self.inputs, self._sizes):
            if port is not self.inputs[0]:
                port.read()
            x = port_sample(port)
            row += [math.nan] * n if x is None else conform(self, port.name, x, n).tolist()
        self.log.add_values(self.time(), row)

    def stop_hook(self) -> None:
        if self.log is not None:
            self.log.push()

    def cleanup_hook(self) -> None:
        if self.log is not None:
            self.log.close()
            self.log = None
