"""SOURCES::TrajectoryPlayer: play a time table (a CSV file or a named trajectory)."""
from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from deployer.core import Output, Property, TaskContext, component
from deployer.core.errors import suggest
from deployer.core.samples import invalid
from deployer.core.types import all_finite


@dataclass
class Trajectory:
    """A trajectory: a table (``times`` rising, ``values`` one row per time, interpolated
    linearly and held after the end) or a function of time with an optional duration."""
    times: np.ndarray | None = None
    values: np.ndarray | None = None
    fn: Callable[[np.ndarray], Any] | None = None
    duration: float | None = None  # None: a function that never ends

    def width(self) -> int:
        """Number of values per sample."""
        return self.values.shape[1] if self.values is not None else self.sample(0.0).size

    def end(self) -> float | None:
        """Time of the last sample (None: never ends)."""
        return float(self.times[-1]) if self.times is not None else self.duration

    def sample(self, t: float) -> np.ndarray:
        """The values at time ``t`` (a fresh array)."""
        if self.fn is not None:
            out = np.asarray(self.fn(np.array([t])), dtype=float)
            # one row per time; a function may also return the single row flat
            return out[0].copy() if out.ndim == 2 else out.reshape(-1).copy()
        times, values = self.times, self.values
        if t <= times[0]:
            return values[0].copy()
        if t >= times[-1]:
            return values[-1].copy()
        j = int(times.searchsorted(t, side="right"))  # times[j-1] <= t < times[j]
        w = (t - times[j - 1]) / (times[j] - times[j - 1])
        return values[j - 1] + w * (values[j] - values[j - 1])


_TRAJECTORIES: dict[str, Trajectory] = {}


def _table(times: Any, values: Any, what: str) -> Trajectory:
    t = np.asarray(times, dtype=float).reshape(-1)
    v = np.asarray(values, dtype=float)
    if v.ndim == 1:
        v = v.reshape(-1, 1)
    if t.size == 0:
        raise ValueError(f"{what}: the table has no rows")
    if v.ndim != 2 or v.shape[0] != t.size:
        raise ValueError(f"{what}: {t.size} times but values of shape {v.shape}")
    if not (np.isfinite(t).all() and np.isfinite(v).all()):
        raise ValueError(f"{what}: the table holds NaN or inf")
    if np.any(np.diff(t) <= 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise ValueError(f"{what}: times must rise strictly (row {k + 2}: {t[k + 1]} after {t[k]})")
    return Trajectory(times=t, values=v)


def register_trajectory(name: str, trajectory: Callable[[np.ndarray], Any] | tuple[Any, Any],
                        duration: float | None = None) -> None:
    """Make ``name`` playable by ``TrajectoryPlayer.trajectory``.

    ``trajectory`` is either ``(times, values)`` (times rising, values one row per time;
    it ends at the last time) or a function ``fn(t_array) -> values`` (one row per time)
    that ends after ``duration`` seconds (never, if None). Registering a name again
    replaces it, so a package can refine a built-in one.
    """
    if callable(trajectory):
        if duration is not None and not (math.isfinite(duration) and duration >= 0):
            raise ValueError(f"trajectory {name!r}: duration must be >= 0, got {duration}")
        _TRAJECTORIES[name] = Trajectory(fn=trajectory, duration=duration)
    else:
        times, values = trajectory
        _TRAJECTORIES[name] = _table(times, values, f"trajectory {name!r}")


def trajectory_names() -> list[str]:
    """Every registered trajectory name."""
    return sorted(_TRAJECTORIES)


def lookup_trajectory(name: str) -> Trajectory:
    """The registered trajectory ``name``; KeyError with suggestions if unknown."""
    try:
        return _TRAJECTORIES[name]
    except KeyError:
        raise KeyError(f"no trajectory named {name!r}{suggest(name, _TRAJECTORIES)}; "
                       f"known: {', '.join(trajectory_names()) or 'none'}") from None


def load_csv(path: str | Path) -> Trajectory:
    """Read a CSV file: a header row, then rows of time and values."""
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except OSError as exc:
        raise ValueError(f"cannot read {path}: {exc.strerror or exc}") from None
    except ValueError as exc:
        raise ValueError(f"{path} is not a CSV of numbers after its header row: {exc}") from None
    if data.shape[0] == 0 or data.shape[1] < 2:
        raise ValueError(f"{path} needs a time column and at least one value column, "
                         f"found {data.shape[1]} column(s) in {data.shape[0]} row(s)")
    return _table(data[:, 0], data[:, 1:], str(path))


def _one_source(comp: TaskContext, trajectory: str) -> str | None:
    if bool(comp.file) != bool(trajectory):
        return None
    return (f"and file: set exactly one of them (file {comp.file!r}, trajectory {trajectory!r})")


# A built-in, so the player is usable without any package registering one.
register_trajectory("ramp", (np.array([0.0, 1.0]), np.array([[0.0], [1.0]])))


@component("SOURCES::TrajectoryPlayer")
class TrajectoryPlayer(TaskContext):
    """Play a trajectory against the engine clock: linear interpolation between rows, the
    last row held at the end; ``done`` turns true then and the run is asked to finish
    (unless ``loop``, which restarts it and never reports done).

    The source is ``file`` (a CSV: header row, then time [s] and vector_size values per
    row) or ``trajectory`` (a name registered with ``register_trajectory``); exactly one.
    Time 0 of the trajectory is the moment the component starts. Configure loads the
    source (start loads it again if it was changed since).

    Bad data: a table is checked when it is loaded (finite, rising times, vector_size
    columns). A registered function that gives NaN or inf at some time has them written
    as they are; one that gives another number of values than vector_size writes NaN
    (invalid) instead. Each is reported once per start.
    """

    vector_size = Property("int", 1, "number of values per row", min=1, structural=True)
    file = Property("string", "", "CSV file: header row, then time [s], values...; relative "
                    "paths from the working directory", structural=True)
    trajectory = Property("string", "", "name of a registered trajectory (instead of file)",
                          check=_one_source, structural=True)
    loop = Property("bool", False, "restart at the end instead of finishing")

    out = Output("doubles", size="vector_size", doc="the trajectory's values now")
    done = Output("bool", doc="true once the end is reached (never while looping)")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.source: Trajectory | None = None
        self._loaded_key: tuple | None = None
        self.t_start = 0.0
        self.finished = False

    def _load(self) -> None:
        key = (self.file, self.trajectory, self.vector_size)
        if key == self._loaded_key:
            return
        if self.file:
            try:
                source = load_csv(self.file)
            except ValueError as exc:
                self.require(False, f"{self.name}: property file {self.file!r}: {exc}")
        else:
            try:
                source = lookup_trajectory(self.trajectory)
            except KeyError as exc:
                self.require(False, f"{self.name}: property trajectory: {exc.args[0]}")
        try:
            width = source.width()
        except Exception as exc:  # a registered function that fails is a configuration error
            self.require(False, f"{self.name}: trajectory {self.trajectory!r} failed at t=0: "
                         f"{type(exc).__name__}: {exc}")
        self.require(width == self.vector_size,
                     f"{self.name}: the trajectory ({self.file or self.trajectory!r}) has {width} "
                     f"value columns, property vector_size is {self.vector_size}")
        self.source = source
        self._loaded_key = key

    def configure_hook(self) -> bool:
        self._loaded_key = None  # configure re-reads the file
        self._load()
        return True

    def start_hook(self) -> bool:
        self._load()  # only if a property changed since configure
        self.t_start = self.time()
        self.finished = False
        end = self.source.end()
        if end is not None and not self.loop and self.engine is not None:
            self.engine.expected_end = self.t_start + end    # the run's ETA
        return True

    def update_hook(self) -> None:
        src = self.source
        t = self.time() - self.t_start
        end = src.end()
        at_end = False
        if end is not None:
            if self.loop and end > 0:
                t = math.fmod(t, end)
            elif t >= end - 1e-9:
                t, at_end = end, True
        values = src.sample(t)
        if values.size != self.vector_size:
            self.report_once("size", f"trajectory {self.trajectory!r} gave {values.size} values at "
                             f"t={t:g} s where vector_size is {self.vector_size}: out reads NaN",
                             logging.ERROR)
            values = invalid(self.vector_size)
        elif not all_finite(values):
            self.report_once("values", f"trajectory {self.trajectory!r} gave {values.tolist()} at "
                             f"t={t:g} s: written as they are", logging.ERROR)
        self.out.write(values)
        self.done.write(at_end)
        if at_end and not self.finished:
            self.finished = True
            if self.engine is not None:
                self.engine.request_finish(self.name, "trajectory done")
