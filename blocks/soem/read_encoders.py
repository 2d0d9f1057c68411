"""SOEM::ReadEncoders: wrapping encoder counters to unwrapped SI positions and velocities."""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component, operation
from deployer.core.errors import DeployerError
from deployer.core.samples import conform
from deployer.core.types import all_finite, entries

MAX_ENCODERS = 10


def _encoder_count(comp: TaskContext, enc2si: np.ndarray) -> str | None:
    n = len(enc2si)
    if 1 <= n <= MAX_ENCODERS:
        return None
    return f"has {entries(n)}; it sets the number of encoders, which must be 1..{MAX_ENCODERS}"


def _one_offset_per_encoder(comp: TaskContext, offset: np.ndarray) -> str | None:
    n = len(comp.enc2SI)
    if len(offset) in (0, n):
        return None
    return f"has {entries(len(offset))}, enc2SI has {n} (offset must be empty or one per encoder)"


#: Counter values below this convert to float exactly (float(value) is what the general
#: path of _raw_value does, so above it a value may round).
_EXACT = 2 ** 53


@component("SOEM::ReadEncoders")
class ReadEncoders(TaskContext):
    """Unwrap N wrapping encoder counters into SI positions, velocities and counts.

    Per encoder ``i``: the raw counter (0 .. encoderbits-1) is unwrapped by counting a
    turn whenever it jumps by more than half the range between two samples (forwards
    past the top or backwards past zero). ``out = enc2SI * counts + base``, where
    ``base`` makes the first sample after configure read ``offset`` (0 by default);
    ``in_reNull`` does the same again, ``in_init`` / ``ResetEncoders`` make the current
    position read the given values. ``vel`` is the change in SI position between two
    samples of that encoder divided by the engine-clock time between them. Nothing is
    written until every encoder has delivered a sample.

    Every property is checked at configure (and on every write while running);
    ``encoderbits`` and ``enc2SI`` shape the unwrapping and the ports, so they cannot
    change while running.

    Bad data: a sample that is not a counter value (NaN, not an integer) makes that
    encoder's ``out``, ``vel`` and ``out_enc`` NaN until its next valid sample; the
    unwrapping keeps its last valid count, and the next valid sample's velocity is taken
    over the whole gap. A counter value outside ``0..encoderbits-1`` is taken modulo the
    range. ``in_init`` follows the library's size rule (missing elements read as 0, extra
    ones are ignored: deployer/core/samples.py); a command with a NaN or inf is ignored
    (the positions keep their calibration). Each is reported once.
    """

    encoderbits = Property("int", 65536, "counter range: the raw value wraps at this count "
                           "(65536 for a 16-bit counter)", unit="counts", min=2, structural=True)
    enc2SI = Property("array", [], "SI units per count, one entry per encoder (1..10); "
                      "its length sets the number of encoders", unit="rad/count or m/count",
                      check=_encoder_count, structural=True)
    offset = Property("array", [], "position at the first sample and after a reNull, one per "
                      "encoder; empty means zeros", unit="rad or m", check=_one_offset_per_encoder)

    out = Output("doubles", size="n_encoders", doc="position per encoder [SI]")
    vel = Output("doubles", size="n_encoders", doc="velocity per encoder [SI/s], engine-clock "
                 "finite difference between samples")
    out_enc = Output("doubles", size="n_encoders", doc="unwrapped counts per encoder "
                     "(first raw value plus turns * encoderbits)")
    in_reNull = Input("bool", doc="true: the current positions become offset again")
    in_init = Input("doubles", size="n_encoders", doc="the current positions become these values")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        #: number of encoders (len(enc2SI) at configure): the size of every vector port
        self.n_encoders = 0
        self._enc_ports: list[Any] = []
        self._e2si: list[float] = []
        self._range = self.encoderbits
        self._reset_state()

    # -- lifecycle ---------------------------------------------------------------------
    def configure_hook(self) -> bool:
        self.check_properties()  # offset too: the real scripts set everything before configure
        n = self.n_encoders = len(self.enc2SI)
        # a second configure keeps the ports it declares again, and their connections
        self._enc_ports = [self.add_input(f"enc{i}_in", "EncoderMsg", event=(i == 1),
                                          doc=f"raw counter of encoder {i}" + (" (triggers)" if i == 1 else ""))
                           for i in range(1, n + 1)]
        self._reset_state()
        return True

    def start_hook(self) -> bool:
        # enc2SI is structural: one changed since configure is refused by the core
        for port in self._enc_ports:
            self.require(port.connected(), f"{self.name}: input {port.name} is not connected "
                         f"(enc2SI has {self.n_encoders} entries, so enc1_in..enc{self.n_encoders}_in "
                         "are needed)")
        # both are fixed while running (structural): the update reads them as plain numbers
        self._e2si = self.enc2SI.tolist()
        self._range = self.encoderbits
        # the unwrapping and the calibration survive a stop/start; the velocity does not,
        # since the time between the last sample before the stop and the next is arbitrary
        self._t_last = [None] * self.n_encoders
        self._vel = [0.0] * self.n_encoders
        return True

    def cleanup_hook(self) -> None:
        self._enc_ports = []   # the core removes the ports configure made
        self.n_encoders = 0
        self._reset_state()

    def _reset_state(self) -> None:
        # the per-encoder state in lists of floats: the update works on one element at a
        # time, and numpy's scalar indexing and arithmetic cost ~0.1-0.3 us an operation
        n = self.n_encoders
        self._raw: list[int | None] = [None] * n  # the last valid counter value
        self._heard = [False] * n                  # delivered anything since configure
        self._bad = [False] * n                    # the latest sample was not a counter value
        self._turns = [0] * n
        self._counts = [0.0] * n
        self._base = [0.0] * n
        self._vel = [0.0] * n
        self._t_last: list[float | None] = [None] * n
        self._pending: np.ndarray | None = None  # a reset asked for before every encoder reported

    # -- run time ----------------------------------------------------------------------
    def update_hook(self) -> None:
        now = self.time()
        bits = self._range
        half = bits / 2.0
        e2si = self._e2si
        for i, port in enumerate(self._enc_ports):
            status, msg = port.read()
            if status != NewData:
                continue
            self._heard[i] = True
            raw = self._raw_value(i, msg)
            if raw is None:
                self._bad[i] = True
                continue
            self._bad[i] = False
            prev = self._raw[i]
            if prev is None:
                self._raw[i] = raw
                self._counts[i] = float(raw)
                self._base[i] = float(self._offset(i) - e2si[i] * raw)
                self._t_last[i] = now
                continue
            jump = raw - prev
            if jump > half:        # went backwards through zero
                self._turns[i] -= 1
            elif jump < -half:     # went forwards through the top
                self._turns[i] += 1
            counts = self._turns[i] * bits + raw
            t_last = self._t_last[i]
            if t_last is not None and now > t_last:
                self._vel[i] = e2si[i] * (counts - self._counts[i]) / (now - t_last)
            self._raw[i] = raw
            self._counts[i] = float(counts)
            self._t_last[i] = now
        # the resets, read here so the fused schedule inlines the reads
        status, renull = self.in_reNull.read()
        if status == NewData and renull:
            self._renull()
        status, init = self.in_init.read()
        if status == NewData:
            self._init(init)
        if False in self._heard:
            return
        if self._pending is not None and self._all_seen():
            self._set_positions(self._pending)
            self._pending = None
        if True in self._bad or None in self._raw:
            self._write_with_nan()
            return
        # enc2SI * counts + base element by element: the same two roundings as numpy's
        self.out.write(np.array([e * c + b for e, c, b in zip(e2si, self._counts, self._base)]))
        self.vel.write(np.array(self._vel))
        self.out_enc.write(np.array(self._counts))

    def _write_with_nan(self) -> None:
        """The outputs with NaN for every encoder whose latest sample was not a counter."""
        nan = math.nan
        good = [not bad and raw is not None for bad, raw in zip(self._bad, self._raw)]
        self.out.write(np.array([e * c + b if ok else nan for ok, e, c, b
                                 in zip(good, self._e2si, self._counts, self._base)]))
        self.vel.write(np.array([v if ok else nan for ok, v in zip(good, self._vel)]))
        self.out_enc.write(np.array([c if ok else nan for ok, c in zip(good, self._counts)]))

    def _raw_value(self, i: int, msg: Any) -> int | None:
        value = getattr(msg, "value", None)
        if type(value) is int and 0 <= value < self._range and value < _EXACT:
            return value  # what the checks below make of a counter value in range
        try:
            raw = float(value)
        except (TypeError, ValueError):
            raw = math.nan
        if not math.isfinite(raw) or not raw.is_integer():
            self.report_once(f"bad{i}", f"enc{i + 1}_in delivered {value!r}, not a counter "
                             "value: that encoder reads NaN until its next valid sample",
                             until="configure")
            return None
        raw_int = int(raw)
        if not 0 <= raw_int < self._range:
            self.report_once(f"range{i}", f"enc{i + 1}_in delivered {raw_int}, outside "
                             f"0..{self._range - 1} (encoderbits): taken modulo the range",
                             until="configure")
            raw_int %= self._range
        return raw_int

    def _renull(self) -> None:
        """in_reNull delivered true."""
        self._pending = None
        if self._all_seen():
            self._base = (np.array([self._offset(i) for i in range(self.n_encoders)])
                          - self.enc2SI * np.array(self._counts)).tolist()
        # before every encoder reported, the first sample nulls anyway

    def _init(self, init: Any) -> None:
        """in_init delivered new positions."""
        values = conform(self, "in_init", init, self.n_encoders)
        if not all_finite(values):
            self.report_once("init", f"in_init delivered {values.tolist()}, not {self.n_encoders} "
                             "finite positions: ignored, the calibration stays", until="configure")
            return
        self._request_positions(values)

    def _request_positions(self, values: np.ndarray) -> None:
        if self._all_seen():
            self._set_positions(values)
        else:
            self._pending = values.copy()

    def _set_positions(self, values: np.ndarray) -> None:
        self._base = (values - self.enc2SI * np.array(self._counts)).tolist()

    def _all_seen(self) -> bool:
        """Every encoder has delivered a valid counter value."""
        return self.n_encoders > 0 and None not in self._raw  # the raw values are ints or None

    def _offset(self, i: int) -> float:
        return float(self.offset[i]) if len(self.offset) else 0.0

    # -- operations --------------------------------------------------------------------
    @operation(name="ResetEncoders")
    def reset_encoders(self, values: Any) -> bool:
        """Make the current positions read ``values`` (one per encoder, SI units)."""
        try:
            arr = np.asarray(values, dtype=float).ravel()
        except (TypeError, ValueError):
            raise DeployerError(f"{self.name}.ResetEncoders expects an array of "
                                f"{self.n_encoders} doubles, got {values!r}") from None
        if arr.size != self.n_encoders or not all_finite(arr):
            raise DeployerError(f"{self.name}.ResetEncoders expects {self.n_encoders} finite "
                                f"values (one per encoder), got {list(arr)}")
        self._request_positions(arr)
        return True
