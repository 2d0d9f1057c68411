"""Read a log written by ``deployer sergio/*.ops --record``, and the SERGIO constants around it.

A deployer log is a CSV with a ``time`` column and one column per recorded
number, named ``Comp.port[i]`` (vectors) or ``Comp.port.field[i]`` (messages,
e.g. ``Soem.Slave_1003.pwmDutyMotors.values[0]``). Rows before every recorded
port has produced a sample are padded with NaN by the recorder; they are
dropped. A NaN anywhere later is an error naming the line.

Also here: the actuator chain of the simulated bus (command bits to motor
torque, from ``sergio/bus.yaml``) and the frame-loss detector (held rows).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from scipy import stats

from analysis.errors import InputError
from analysis.traces import read_table

#: The bus cycle of the SERGIO scripts (Soem's activity period, TS = 0.001 s).
BUS_PERIOD = 0.001


@dataclass(frozen=True)
class Log:
    """The numeric columns of a deployer log, by header name."""

    name: str
    t: np.ndarray
    columns: dict[str, np.ndarray]
    first_line: int            # file line of the first kept row (after leading NaN rows)

    @property
    def period(self) -> float:
        """Median time step [s]."""
        return float(np.median(np.diff(self.t)))


def read_log(path: str | Path) -> Log:
    """Read a deployer CSV log; raise InputError with a one-line reason if unusable."""
    path = Path(path)
    trace = read_table(path)
    header, table = trace.columns, trace.data
    if "time" not in header:
        raise InputError(f"{path}: no column 'time' (a deployer --record log starts with it); "
                         f"columns are: {', '.join(header[:12])}{' ...' if len(header) > 12 else ''}")
    # the recorder pads rows before a port's first sample with NaN: drop those leading rows
    bad = ~np.all(np.isfinite(table), axis=1)
    start = int(np.argmin(bad)) if not bad.all() else table.shape[0]
    if start == table.shape[0]:
        raise InputError(f"{path}: no complete row (every row has an empty or NaN cell)")
    later = np.nonzero(bad[start:])[0]
    if later.size:
        i = start + int(later[0])
        j = int(np.nonzero(~np.isfinite(table[i]))[0][0])
        raise InputError(f"{path}: line {trace.line(i)}: column {header[j]!r} is not a finite number")
    table = table[start:]
    t = table[:, header.index("time")]
    if t.size < 2:
        raise InputError(f"{path}: fewer than two data rows")
    steps = np.diff(t)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0))
        raise InputError(f"{path}: line {trace.line(start + k + 1)}: time column 'time' is not "
                         f"increasing ({t[k]:g} -> {t[k + 1]:g})")
    return Log(path.name, t, {h: table[:, j] for j, h in enumerate(header)}, trace.line(start))


def signal(log: Log, candidates: Sequence[str], count: int, what: str) -> tuple[str, np.ndarray]:
    """The first candidate port with ``count`` columns ``PORT[0..count-1]``: (port, N x count)."""
    for port in candidates:
        names = [f"{port}[{i}]" for i in range(count)]
        if all(n in log.columns for n in names):
            return port, np.column_stack([log.columns[n] for n in names])
    wanted = " or ".join(f"{p}[0..{count - 1}]" for p in candidates)
    partial = [n for p in candidates for n in log.columns if n.startswith(p + "[")]
    found = f" (found only {', '.join(partial)})" if partial else ""
    raise InputError(f"{log.name}: missing columns for {what}: {wanted}{found}; record them "
                        f"with deployer ... --record LOG.csv --ports {candidates[0]},...")


def parse_ports(spec: str | None, known: Mapping[str, Sequence[str]]) -> dict[str, list[str]]:
    """``--columns position=Encoders.out,command=OutputLimit.out``: logical signal -> ports."""
    out = {key: list(value) for key, value in known.items()}
    if not spec:
        return out
    for item in spec.split(","):
        key, sep, value = (part.strip() for part in item.partition("="))
        if not sep or not value:
            raise InputError(f"--columns: expected SIGNAL=PORT, got {item.strip()!r}")
        if key not in known:
            raise InputError(f"--columns: unknown signal {key!r} (known: {', '.join(known)})")
        out[key] = [value]
    return out


# ---------------------------------------------------------------------------- the actuator chain
@dataclass(frozen=True)
class Actuators:
    """Command bits -> motor torque per channel, as the bus description wires them."""

    names: tuple[str, ...]
    clamp: np.ndarray          # [bits]
    volts_per_bit: np.ndarray  # [V/bit], signed
    amp_gain: np.ndarray       # [A/V]
    amp_limit: np.ndarray      # [A]
    torque_constant: np.ndarray  # [Nm/A]
    sign: np.ndarray
    offset_bits: np.ndarray    # [bits] the amplifiers' own offsets (nominal)
    delay_cycles: float        # command logged -> torque acting, centre of the cycle [cycles]

    @property
    def nm_per_bit(self) -> np.ndarray:
        """Motor torque per command bit [Nm/bit] in the linear range."""
        return self.sign * self.torque_constant * self.amp_gain * self.volts_per_bit

    def torque(self, bits: np.ndarray, offsets: np.ndarray | None = None) -> np.ndarray:
        """Motor torques [Nm] of logged commands (N x channels): rounded and clamped as the
        board does, plus the amplifier offsets, through the current limit."""
        offset = self.offset_bits if offsets is None else offsets
        board = np.clip(np.round(bits), -self.clamp, self.clamp)
        current = np.clip(self.amp_gain * (board + offset) * self.volts_per_bit,
                          -self.amp_limit, self.amp_limit)
        return self.sign * self.torque_constant * current


def actuators(targets: Sequence[str], bus_path: str | None = None) -> Actuators:
    """The nominal actuator chain of ``targets`` (e.g. legs, trunk) from the bus description."""
    from blocks.sim import load_bus_spec
    from sergio.bus import DEFAULT_BUS
    spec = load_bus_spec(bus_path or DEFAULT_BUS)
    drives = {d.target: d for s in spec.slaves for d in getattr(s, "drives", ())}
    missing = [t for t in targets if t not in drives]
    if missing:
        raise InputError(f"bus description {spec.path}: no drive for {', '.join(missing)}")
    ds = [drives[t] for t in targets]
    pick = lambda attr: np.array([float(getattr(d, attr)) for d in ds])  # noqa: E731
    # a command logged at tick k is read by the master at k+1 (+ delay_commands) and acts
    # over one cycle; the encoders logged at k were sampled delay_sensors cycles earlier
    lag = 1.5 + spec.delay_commands + spec.delay_sensors
    return Actuators(tuple(targets), pick("clamp_bits"), pick("volts_per_bit"), pick("amp_gain"),
                     pick("amp_limit"), pick("torque_constant"), pick("sign"), pick("offset_bits"),
                     lag)


def nominal_frame_loss(bus_path: str | None = None) -> tuple[float, float]:
    """(burst probability per cycle, mean burst length) of the nominal bus."""
    from blocks.sim import load_bus_spec
    from sergio.bus import DEFAULT_BUS
    spec = load_bus_spec(bus_path or DEFAULT_BUS)
    return spec.frame_loss_probability, 0.5 * (spec.burst_min + spec.burst_max)


# ---------------------------------------------------------------------------- frame loss
@dataclass(frozen=True)
class HeldRows:
    """Rows that repeat the previous one exactly while the axes move: lost frames."""

    mask: np.ndarray           # True on held rows
    bursts: list[tuple[float, int]]   # (start time, length in rows)
    observable: int            # rows on which a held frame would be visible


def count_size(positions: np.ndarray) -> np.ndarray:
    """The quantisation step of each position column: its smallest nonzero change."""
    out = np.zeros(positions.shape[1])
    for j in range(positions.shape[1]):
        steps = np.abs(np.diff(positions[:, j]))
        steps = steps[steps > 1e-12 * max(1.0, float(np.max(np.abs(positions[:, j]))))]
        out[j] = float(steps.min()) if steps.size else np.inf
    return out


def held_rows(log: Log, positions: np.ndarray, others: np.ndarray | None = None) -> HeldRows:
    """Find lost frames in a log at the bus rate: every signal equals the previous row exactly.

    A lost frame leaves the encoders unread, so the whole event-driven chain holds its
    outputs: positions and commands repeat the previous row. That is only telling where
    the encoders would have moved by at least two counts in a cycle, so only those rows
    count as observable. ``others`` (e.g. commands) must repeat too, if given.
    """
    n = log.t.size
    counts = count_size(positions)
    same = np.zeros(n, dtype=bool)
    everything = positions if others is None else np.column_stack([positions, others])
    same[1:] = np.all(everything[1:] == everything[:-1], axis=1)
    # moving on both sides: the mean step over the rows before, and over the rows after
    # (which catch up what a held stretch missed), at least two counts a cycle
    span = 5
    before, after = np.zeros_like(positions), np.zeros_like(positions)
    if n > 2 * span + 1:
        before[span + 1:] = (positions[span:-1] - positions[:-span - 1]) / span
        after[:-span] = (positions[span:] - positions[:-span]) / span
    fast = np.any((np.abs(before) >= 2.0 * counts) & (np.abs(after) >= 2.0 * counts), axis=1)
    mask = same & fast
    bursts: list[tuple[float, int]] = []
    k = 0
    while k < n:
        if mask[k]:
            j = k
            while j < n and mask[j]:
                j += 1
            bursts.append((float(log.t[k]), j - k))
            k = j
        else:
            k += 1
    return HeldRows(mask, bursts, int(fast.sum()))


def frame_loss_finding(held: HeldRows, probability: float, mean_burst: float,
                       alpha: float) -> dict | None:
    """A frame_loss finding if the held rows are significantly more than the nominal bus loses."""
    observed = len(held.bursts)
    expected = probability * held.observable
    p = float(stats.poisson.sf(observed - 1, expected)) if observed else 1.0
    if observed == 0 or p >= alpha:
        return None
    lost = int(sum(length for _, length in held.bursts))
    rate = observed / max(held.observable, 1)
    return {
        "cause": "frame_loss",
        "parameters": {"probability": rate, "mean_burst": lost / observed,
                       "longest_burst": int(max(length for _, length in held.bursts)),
                       "lost_frames": lost},
        "rms_after": None,
        "gain": 0.0,
        "evidence": {
            "signature": (f"{observed} bursts of held rows ({lost} cycles) in {held.observable} "
                          f"observable cycles, {expected:.3g} expected from the nominal bus "
                          f"(burst probability {probability:g} per cycle): frames lost more often "
                          f"than the nominal bus loses them"),
            "p_value": p,
            "added_parameters": 0,
            "first_bursts": [{"time": round(t, 6), "cycles": c} for t, c in held.bursts[:5]],
            "nominal": {"probability": probability, "mean_burst": mean_burst},
        },
    }


def is_bus_rate(log: Log) -> bool:
    """Tell whether the log has a row every bus cycle (needed to see held frames)."""
    return bool(abs(log.period - BUS_PERIOD) <= 0.05 * BUS_PERIOD)


def finite(value: float) -> float | None:
    """JSON-safe float."""
    return value if math.isfinite(value) else None
