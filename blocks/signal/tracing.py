"""Signal::Tracing: record vector inputs to a CSV file, streaming."""
from __future__ import annotations

import numpy as np

from deployer.core import NewData, Property, TaskContext, component
from deployer.core.files import output_path
from deployer.core.recorder import CsvLog, port_sample
from deployer.core.types import flatten


@component("Signal::Tracing")
class Tracing(TaskContext):
    """Record ``in1..inN`` every time ``in1`` receives data (TU/e ``Signal::Tracing``).

    Ours streams rows to ``filename`` as they come instead of holding ``buffersize``
    samples in memory until stop, so a failure or Ctrl-C loses nothing; ``buffersize``
    still bounds the number of rows (0: unbounded). Columns are named after the
    output port feeding each input (``Controller.jointErrors[0]``), time comes from
    the engine clock. Stop pushes the rows to disk and keeps the file open: a start
    after it (a supervisor restarting the part after a safety trip) appends to the same
    file instead of overwriting the log of the trip; cleanup closes it, and the next
    start after a configure begins a new file. When the folder of ``filename`` does not
    exist, the file is written in the working folder under its own name, and the component
    says where.
    """

    vector_sizes = Property("array", [1.0], "size of each input vector, one entry per input")
    buffersize = Property("double", 0.0, "maximum number of rows recorded (0: unbounded)")
    filename = Property("string", "tracing.csv", "CSV file written")
    Ts = Property("double", 0.001, "sampling time of the traced loop (kept for compatibility)", unit="s")

    def configure_hook(self) -> bool:
        sizes = [int(v) for v in self.vector_sizes]
        self.require(sizes and all(s > 0 for s in sizes),
                     f"{self.name}: vector_sizes must list positive sizes, got {list(self.vector_sizes)}")
        self.require(self.filename != "", f"{self.name}: filename is empty")
        self._sizes = sizes
        self.inputs = [self.add_input(f"in{i + 1}", "doubles", event=(i == 0), size=s)
                       for i, s in enumerate(sizes)]
        return True

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.log: CsvLog | None = None

    def start_hook(self) -> bool:
        path = output_path(self, self.filename)
        if self.log is not None and (self.log.path != path or self.log.closed):
            self.log.close()
            self.log = None
        if self.log is None:
            self.log = CsvLog(path)
        return True

    def update_hook(self) -> None:
        status, _ = self.inputs[0].read()
        if status != NewData:
            return
        if self.buffersize > 0 and self.log.rows >= self.buffersize:
            return
        if self.log.columns is not None:
            samples = []
            for port in self.inputs:
                if port is not self.inputs[0]:
                    port.read()
                samples.append(port_sample(port))
            # the usual row, 1-D float64 arrays of the declared sizes, as a list of floats:
            # add_values formats each number as repr(float(v)), the same text for a float
            # as for the numpy scalar that iterating the concatenated array gives, without
            # making one numpy scalar per column
            row: list[float] = []
            for x, n in zip(samples, self._sizes):
                if type(x) is not np.ndarray or x.dtype != np.float64 or x.shape != (n,):
                    break
                row += x.tolist()
            else:
                self.log.add_values(self.time(), row)
                return
            if all(x is not None and len(x) == n for x, n in zip(samples, self._sizes)):
                self.log.add_values(self.time(), np.concatenate(samples))
                return
        values = []
        complete = True
        for port in self.inputs:
            if port is not self.inputs[0]:
                port.read()
            sample = port_sample(port)
            if sample is None:
                complete = False
                continue
            source = port.channels[0].output.full_name if port.channels else port.full_name
            values.extend(flatten(source, sample))
        self.log.add(self.time(), values, complete)

    def stop_hook(self) -> None:
        if self.log is not None:
            self.log.flush()

    def cleanup_hook(self) -> None:
        if self.log is not None:
            self.log.close()
            self.log = None
