"""SOEM::ReadEncoders: wrapping encoder counters to unwrapped SI positions and velocities."""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component, operation
from deployer.core.errors import DeployerError
from deployer.core.types import all_finite

MAX_ENCODERS = 10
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
    samples of that encoder divided by the engine-clock time between them.
    """

    encoderbits = Property("int", 65536, "counter range: the raw value wraps at this count "
                           "(65536 for a 16-bit counter)", unit="counts")
    enc2SI = Property("array", [], "SI units per count, one entry per encoder (1..10); "
                      "its length sets the number of encoders", unit="rad/count or m/count")
    offset = Property("array", [], "position at the first sample and after a reNull, one per "
                      "encoder; empty means zeros", unit="rad or m")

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
        self._reset_state()

    # -- lifecycle ---------------------------------------------------------------------
    def configure_hook(self) -> bool:
        n = len(self.enc2SI)
        self.require(1 <= n <= MAX_ENCODERS,
                     f"{self.name}: property enc2SI has {n} entries; it sets the number of "
                     f"encoders, which must be 1..{MAX_ENCODERS}")
        self.require(bool(np.all(np.isfinite(self.enc2SI))),
                     f"{self.name}: property enc2SI must be finite, got {list(self.enc2SI)}")
        self.require(self.encoderbits >= 2,
                     f"{self.name}: property encoderbits must be >= 2, got {self.encoderbits}")
        self.require(len(self.offset) in (0, n),
                     f"{self.name}: property offset has {len(self.offset)} entries, "
                     f"enc2SI has {n} (offset must be empty or one per encoder)")
        self.require(bool(np.all(np.isfinite(self.offset))),
                     f"{self.name}: property offset must be finite, got {list(self.offset)}")
        self.n_encoders = n
        # keep ports that already exist (and their connections) on a second configure
        for i in range(1, MAX_ENCODERS + 1):
            name = f"enc{i}_in"
            if i <= n and name not in self.ports:
                self.add_input(name, "EncoderMsg", event=(i == 1),
                               doc=f"raw counter of encoder {i}" + (" (triggers)" if i == 1 else ""))
            elif i > n and name in self.ports:
                self.remove_port(name)
        self._enc_ports = [self.ports[f"enc{i}_in"] for i in range(1, n + 1)]
        self._reset_state()
        return True

    def start_hook(self) -> bool:
        for port in self._enc_ports:
            self.require(port.connected(), f"{self.name}: input {port.name} is not connected "
                         f"(enc2SI has {self.n_encoders} entries, so enc1_in..enc{self.n_encoders}_in "
                         "are needed)")
        # the unwrapping and the calibration survive a stop/start; the velocity does not,
        # since the time between the last sample before the stop and the next is arbitrary
        self._t_last = [None] * self.n_encoders
        self._vel = [0.0] * self.n_encoders
        return True

    def cleanup_hook(self) -> None:
        for i in range(1, MAX_ENCODERS + 1):
            self.remove_port(f"enc{i}_in")
        self._enc_ports = []
        self.n_encoders = 0
        self._reset_state()

    def _reset_state(self) -> None:
        # the per-encoder state in lists of floats: the update works on one element at a
        # time, and numpy's scalar indexing and arithmetic cost ~0.1-0.3 us an operation
        n = self.n_encoders
        self._raw: list[int | None] = [None] * n
        self._turns = [0] * n
        self._counts = [0.0] * n
        self._base = [0.0] * n
        self._vel = [0.0] * n
        self._t_last: list[float | None] = [None] * n
        self._pending: np.ndarray | None = None  # a reset asked for before every encoder reported

    # -- run time ----------------------------------------------------------------------
    def update_hook(self) -> None:
        now = self.time()
        half = self.encoderbits / 2.0
        e2si = self.enc2SI
        # enc2SI as floats, unless a script made it something else while running (then
        # numpy's indexing, broadcasting or error, as ever)
        fast = type(e2si) is np.ndarray and e2si.dtype == np.float64 and e2si.shape == (self.n_encoders,)
        if fast:
            e2si = e2si.tolist()
        for i, port in enumerate(self._enc_ports):
            status, msg = port.read()
            if status != NewData:
                continue
            raw = self._raw_value(i, msg)
            if raw is None:
                continue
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
            counts = self._turns[i] * self.encoderbits + raw
            t_last = self._t_last[i]
            if t_last is not None and now > t_last:
                c = self._counts[i]
                if not fast:
                    c = np.float64(c)  # numpy's promotion, with the counts' former element type
                self._vel[i] = float(e2si[i] * (counts - c) / (now - t_last))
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
        if not self._all_seen():
            return
        if self._pending is not None:
            self._set_positions(self._pending)
            self._pending = None
        if fast:  # enc2SI * counts + base element by element: the same two roundings
            self.out.write(np.array([e * c + b for e, c, b in zip(e2si, self._counts, self._base)]))
        else:
            self.out.write(self.enc2SI * np.array(self._counts) + np.array(self._base))
        self.vel.write(np.array(self._vel))
        self.out_enc.write(np.array(self._counts))

    def _raw_value(self, i: int, msg: Any) -> int | None:
        value = getattr(msg, "value", None)
        if type(value) is int and 0 <= value < self.encoderbits and value < _EXACT:
            return value  # what the checks below make of a counter value in range
        try:
            raw = float(value)
        except (TypeError, ValueError):
            raw = math.nan
        if not math.isfinite(raw) or not raw.is_integer():
            self.report_once(f"bad{i}", f"enc{i + 1}_in delivered {value!r}, not a counter "
                             "value: sample ignored", until="configure")
            return None
        raw_int = int(raw)
        if not 0 <= raw_int < self.encoderbits:
            self.report_once(f"range{i}", f"enc{i + 1}_in delivered {raw_int}, outside "
                             f"0..{self.encoderbits - 1} (encoderbits): taken modulo the range",
                             until="configure")
            raw_int %= self.encoderbits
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
        values = np.asarray(init, dtype=float).ravel()
        if values.size != self.n_encoders or not all_finite(values):
            self.report_once("init", f"in_init delivered {values.size} values "
                             f"{list(values)}; expected {self.n_encoders} finite ones: ignored",
                             until="configure")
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
