"""Session: one way to run a deployment from Python, used by the ``deployer`` command too.

    from deployer import Session
    with Session(name="HARDWARE") as s:              # the deployer component's name
        s.load("sergio/base.ops")                    # by path, or a package's installed name
        s.set("Safety.maxJointErrors", [1.0, 0.8, 1.0])
        s.at(2.0, 'Supervisor.StopBodyPart("base")')
        log = s.run(duration=5.0, record=["Safety.enable", "Controller.jointErrors"])
    log.to_numpy()                                   # time and the recorded columns
    log.to_pandas()                                  # the same as a DataFrame (needs pandas)

``load`` runs a script up to its top-level ``waitForInterrupt()`` and keeps the rest,
which ``run`` executes after the deployment has run (a script's closing report, say).
A ``waitForInterrupt()`` inside a block or a loop runs the deployment where it stands,
for ``wait_duration`` (None: until a component asks to finish, or Ctrl-C).
"""
from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from .core.component import TaskContext
from .core.engine import Engine
from .core.errors import DeployerError, not_found
from .core.files import note_written
from .core.ports import Port
from .core.recorder import Reporter, RowBuffer
from .deployment import Deployer
from .scripts import resolve_script
from .script.interpreter import Continuation, Interpreter

log = logging.getLogger("deployer")


class RunLog:
    """What ``Session.run(record=...)`` recorded: a row per recorded tick, with the columns
    named as the CSV recorder names them (``time``, ``Comp.port[i]``, ``Comp.port.field``)."""

    def __init__(self, buffer: RowBuffer | None, finish_reason: str, sim_time: float, wall: float) -> None:
        self.columns: list[str] = ["time", *(buffer.columns or [])] if buffer is not None else ["time"]
        times = buffer.times if buffer is not None else []
        rows = buffer.rows if buffer is not None else []
        data = np.empty((len(times), len(self.columns)))
        if times:
            data[:, 0] = times
            data[:, 1:] = np.asarray(rows, dtype=float).reshape(len(times), -1)
        self._data = data
        #: Why the run ended ("duration of 5 s reached", "Trajectory finished", ...).
        self.finish_reason = finish_reason
        #: Simulated seconds the run covered, and the wall-clock seconds it took.
        self.sim_time, self.wall = sim_time, wall

    def to_numpy(self) -> np.ndarray:
        """The record as an (n, 1 + columns) float array; column 0 is time (``columns``)."""
        return self._data.copy()

    def to_pandas(self) -> Any:
        """The record as a pandas DataFrame with the same columns (pandas is optional)."""
        try:
            import pandas as pd
        except ImportError:
            raise DeployerError("to_pandas needs pandas (pip install pandas, or the project's "
                                "'pandas' extra); to_numpy needs nothing more") from None
        return pd.DataFrame(self._data, columns=self.columns)

    def __getitem__(self, name: str) -> np.ndarray:
        """One column by its name, or every column of a port (``"Comp.port"``: (n, k))."""
        if name in self.columns:
            return self._data[:, self.columns.index(name)].copy()
        idx = [i for i, c in enumerate(self.columns) if c.startswith(name + "[") or c.startswith(name + ".")]
        if not idx:
            raise not_found("recorded column or port", name, "this run's record", self.columns)
        return self._data[:, idx].copy()

    def __len__(self) -> int:
        return self._data.shape[0]


class Session:
    """A deployer, its engine and its script interpreter, driven from Python.

    ``name`` is the deployer component's name (SERGIO's launch files use HARDWARE),
    ``seed`` the seed of every random source and simulation, ``realtime`` paces the
    ticks on the wall clock, ``fused`` runs the generated schedule (False: the plain
    loop, for debugging; both make the same calls), ``jit`` runs a schedule of compilable
    steps as one numba kernel (False: interpreted; default: unless DEPLOYER_NO_JIT is set).
    """

    def __init__(self, name: str = "Deployer", *, seed: int = 0, realtime: bool = False,
                 fused: bool = True, jit: bool | None = None, wait_duration: float | None = None,
                 out: Callable[[str], None] | None = None) -> None:
        self.engine = Engine(realtime=realtime, fused=fused, jit=jit)
        self.engine.seed = seed
        self.deployer = Deployer(name, self.engine, out=out)
        self.interpreter = Interpreter(self.deployer, on_wait=self._nested_wait)
        self.deployer.on_wait = self._nested_wait
        self.wait_duration = wait_duration
        #: Makes the progress display of each run (deployer/progress.Progress), or None.
        self.progress: Callable[[], Any] | None = None
        #: Scheduled statements that failed: (time, statement, message).
        self.failures: list[tuple[float, str, str]] = []
        #: Called before each run of the deployment (a run or a nested wait), e.g. to
        #: start recording ports that the scripts made.
        self.on_run: list[Callable[[], None]] = []
        self._pending: list[Continuation] = []
        #: The CSV records (``record_to``), closed with the session.
        self.records: list[Reporter] = []
        self._ran = False
        self._closed = False
        self.wall = 0.0

    # -- building the deployment -------------------------------------------------------
    def load(self, script: str | Path) -> None:
        """Run a script (a path, or an installed name such as ``sergio/base.ops``) up to a
        top-level ``waitForInterrupt()``; the rest runs after the next ``run``."""
        path = resolve_script(script)
        folder = path.parent.resolve()
        if folder not in self.deployer.script_dirs:
            self.deployer.script_dirs.append(folder)
        rest = self.interpreter.run_file(path, pause_at_wait=True)
        if rest is not None:
            self._pending.append(rest)

    def load_text(self, text: str, filename: str = "<text>") -> None:
        """Run script text, as ``load`` does with a file."""
        rest = self.interpreter.run_text(text, filename, pause_at_wait=True)
        if rest is not None:
            self._pending.append(rest)

    @property
    def waiting(self) -> bool:
        """True while a loaded script waits at its ``waitForInterrupt()`` for a run."""
        return bool(self._pending)

    def set(self, target: str, value: Any) -> None:
        """Set ``Comp.prop`` and keep it: it wins over what the scripts assign (the
        command line's ``--set``). A component not loaded yet gets it when it is; one that
        is running gets a checked write (Property's rules)."""
        comp, _, prop = target.partition(".")
        if not comp or not prop or "." in prop:
            raise DeployerError(f"{target!r}: expected Comp.prop")
        existing = self.engine.components.get(comp)
        self.deployer.overrides.setdefault(comp, {})[prop] = value   # for check_overrides
        if existing is not None:
            existing.pin(prop, value)       # or when its configure makes the property

    def at(self, t: float, action: str | Callable[["Session"], Any]) -> None:
        """At simulated time ``t`` run a script statement or ``action(session)``. A failing
        statement is logged and kept in ``failures``; the run goes on."""
        if not (isinstance(t, (int, float)) and math.isfinite(t) and t >= 0):
            raise DeployerError(f"at({t!r}, ...): the time must be a finite number of seconds >= 0")
        label = action if isinstance(action, str) else getattr(action, "__name__", "action")

        def fire() -> None:
            try:
                self.statement(action) if isinstance(action, str) else action(self)
            except DeployerError as exc:
                now = self.engine.now()
                self.failures.append((now, label, str(exc)))
                log.error("statement %r scheduled at t=%g s failed at t=%.4f s: %s", label, t, now, exc)
        self.engine.at(float(t), fire)

    def statement(self, text: str) -> Any:
        """Run one script statement (or expression) now and return its value."""
        return self.interpreter.eval_statement(text)

    def component(self, name: str) -> TaskContext:
        """A loaded component (or the deployer) by name."""
        return self.deployer.get_component(name)

    def port(self, name: str) -> Port:
        """A port by ``Comp.port`` or ``Comp.service.port``."""
        return self.deployer.find_port(name)

    def record_to(self, path: str | Path, ports: Iterable[str] | None = None,
                  period: float | None = None) -> Reporter:
        """Record ports (default: every output port) to a CSV file from the next run on,
        every ``period`` seconds (default: every tick), until ``close``."""
        note_written(self.engine, path)       # before the Reporter creates the file
        reporter = Reporter(path, self._ports(ports), self._every(period))
        self.engine.tick_hooks.append(reporter.sample)
        self.records.append(reporter)
        return reporter

    # -- running -----------------------------------------------------------------------
    def run(self, duration: float | None = None, record: Iterable[str] | None = None,
            record_period: float | None = None) -> RunLog:
        """Run the deployment ``duration`` simulated seconds (None: until a component asks
        to finish, or Ctrl-C), recording ``record`` (port names) in memory; then run the
        rest of every script that waited for it. Return the record."""
        if duration is not None and not (math.isfinite(duration) and duration >= 0):
            raise DeployerError(f"run(duration={duration!r}): a finite number of seconds >= 0, or None")
        self.check_overrides()
        buffer = reporter = None
        if record is not None:
            buffer = RowBuffer()
            reporter = Reporter(buffer, self._ports(record), self._every(record_period))
            self.engine.tick_hooks.append(reporter.sample)
        t0, w0 = self.engine.now(), time.perf_counter()
        try:
            reason = self._run_engine(duration)
        finally:
            if reporter is not None:
                self.engine.tick_hooks.remove(reporter.sample)
                reporter.close()
        wall = time.perf_counter() - w0
        pending, self._pending = self._pending, []
        for cont in pending:
            rest = cont.resume()
            if rest is not None:
                self._pending.append(rest)
        return RunLog(buffer, reason, self.engine.now() - t0, wall)

    def _run_engine(self, duration: float | None) -> str:
        for hook in list(self.on_run):
            hook()
        self._ran = True
        t0 = time.perf_counter()
        try:
            reason = self.engine.run(duration, progress=self.progress() if self.progress else None)
        finally:
            self.wall += time.perf_counter() - t0
        log.info("run ended at t=%.3f s: %s", self.engine.now(), reason)
        return reason

    def _nested_wait(self) -> None:
        self.check_overrides()
        self._run_engine(self.wait_duration)

    @property
    def ran(self) -> bool:
        """True once the deployment has run (any ``run`` or nested wait)."""
        return self._ran

    def check_overrides(self) -> None:
        """Refuse an override (``set``) naming a component or property that does not exist
        once the scripts have deployed, with suggestions: before the run, not silently."""
        comps = self.engine.components
        for comp, props in self.deployer.overrides.items():
            if comp not in comps:
                raise not_found("component", comp, f"the deployment (set {comp}.{next(iter(props))})", comps)
            c = comps[comp]
            for prop in props:
                if prop not in c.properties and prop not in c.property_aliases:
                    raise not_found("property", prop, f"component {comp} (set {comp}.{prop})",
                                    [*c.properties, *c.property_aliases])

    def _ports(self, names: Iterable[str] | None) -> list[Port]:
        if names is None:
            return [p for c in self.engine.components.values() for p in c.all_ports() if p.direction == "out"]
        if isinstance(names, str):
            names = names.split(",")
        return [self.port(n.strip()) for n in names if n.strip()]

    def _every(self, period: float | None) -> int:
        if period is None:
            return 1
        if not (math.isfinite(period) and period > 0):
            raise DeployerError(f"record period {period!r}: a positive number of seconds")
        return max(1, round(period / self.engine.tick_period()))

    # -- the end -----------------------------------------------------------------------
    def close(self) -> None:
        """Stop and clean up every component, close the CSV records (idempotent)."""
        if self._closed:
            return
        self._closed = True
        try:
            self.engine.shutdown()
        finally:
            for r in self.records:
                r.close()

    def __enter__(self) -> Session:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


__all__ = ["Session", "RunLog"]
