"""Scenarios: deploy a script, feed it inputs at scheduled times, run it, get numpy arrays.

A property test against a deployment is then a few lines::

    sc = Scenario("sergio/base.ops", sets={"Trajectory.trajectory": "my_short_test"},
                  record=["Safety.enable", "Controller.jointErrors"])
    sc.publish_stream("/cmd_vel", stream)           # [(t, Twist), ...]
    sc.inject("wheel_lifted", "wheel1", 0.5, 0.2)   # Soem.injectFault, simulated seconds
    rec = sc.run(1.0)
    assert rec.bus.currents_when_disabled("Safety").max() == 0.0

Everything runs on the simulated clock of one engine, so a scenario is deterministic:
the same inputs and seed give the same arrays. Time ``t`` in the recording is the time
at the start of each tick; a sample recorded at ``t`` is what the ports held when the
tick had run, and the bus columns are what the I/O boards applied to the plants in it.
"""
from __future__ import annotations

import logging
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from deployer.core import ConnPolicy, TaskContext, connect
from deployer.core.errors import DeployerError
from deployer.core.recorder import port_sample
from deployer.core.types import flatten

log = logging.getLogger("deployer")

#: Component type of the safeties a scenario watches.
SAFETY_TYPE = "SUPERVISORY::Safety"
#: Components whose trips a scenario records besides the safeties (they trip a Safety).
TRIPPING_TYPES = (SAFETY_TYPE, "SUPERVISORY::SafetyInterlock")


@dataclass(frozen=True)
class FaultSpec:
    """One ``Soem.injectFault(kind, target, start, duration[, magnitude])``; times in s."""
    kind: str
    target: str
    start: float
    duration: float
    magnitude: float = math.nan

    def describe(self) -> str:
        """A short label, e.g. ``wheel_lifted wheel1 @0.5 s for 200 ms``."""
        mag = "" if math.isnan(self.magnitude) else f" x{self.magnitude:g}"
        return f"{self.kind} {self.target}{mag} @{self.start:g} s for {self.duration * 1000:g} ms"


@dataclass
class Trip:
    """A Safety that tripped: when, which, why."""
    t: float
    safety: str
    reason: str


class _ScenarioDriver(TaskContext):
    """Owns the output ports a scenario writes into unconnected inputs (dashboardCmd ...)."""


class BusTrace:
    """What the simulated boards did, one row per tick.

    ``lost[k]``: the frame of tick k was lost (the boards kept their previous commands).
    ``enable[slave][k]``: the enable the board applied in tick k. ``currents[slave]``:
    (n, channels) amplifier currents [A] it drove. ``torques[plant]``: (n, motors) motor
    torques [Nm] the plant received; ``brakes[plant]``: (n, motors) engaged brakes.
    ``power_cut[k]``: an emergency line cut the amplifier power.
    """

    def __init__(self) -> None:
        self.lost: np.ndarray = np.zeros(0, dtype=bool)
        self.power_cut: np.ndarray = np.zeros(0, dtype=bool)
        self.enable: dict[str, np.ndarray] = {}
        self.currents: dict[str, np.ndarray] = {}
        self.torques: dict[str, np.ndarray] = {}
        self.brakes: dict[str, np.ndarray] = {}
        #: slave -> plant targets its drives move (``wheel1``, ...), in channel order
        self.drive_targets: dict[str, list[str]] = {}
        #: target -> the plant it belongs to
        self.target_plant: dict[str, str] = {}

    def plants_of(self, slaves: Iterable[str]) -> list[str]:
        """The plants the drives of ``slaves`` move."""
        return sorted({self.target_plant[t] for s in slaves for t in self.drive_targets.get(s, [])})


class Recording:
    """The result of ``Scenario.run``: arrays over ticks, trips, exceptions, log lines."""

    def __init__(self) -> None:
        self.t: np.ndarray = np.zeros(0)
        #: "Comp.port" -> (n, width) float array (bools 0/1, NaN before the first sample)
        self.signals: dict[str, np.ndarray] = {}
        #: "Comp.port" -> column names of the flattened samples
        self.columns: dict[str, list[str]] = {}
        self.bus: BusTrace | None = None
        self.trips: list[Trip] = []
        #: Safety name -> which board slaves its ``enable`` output drives
        self.enables: dict[str, list[str]] = {}
        self.exceptions: list[tuple[float, str, str]] = []
        self.finish_reason = ""
        self.log: list[tuple[float, str, str]] = []   # (t, level name, message)
        self.output: list[str] = []                   # the script's print.ln lines
        self.faults: list[FaultSpec] = []

    def __getitem__(self, port: str) -> np.ndarray:
        """The (n, width) array of ``port``; a 1-wide signal comes back as (n,)."""
        a = self.signals[port]
        return a[:, 0] if a.shape[1] == 1 else a

    @property
    def dt(self) -> float:
        """The base tick [s]."""
        return float(self.t[1] - self.t[0]) if self.t.size > 1 else 0.0

    def index(self, t: float) -> int:
        """The first tick at or after time ``t``."""
        return int(np.searchsorted(self.t, t - 1e-9))

    def first_trip(self, after: float = -math.inf) -> Trip | None:
        """The first trip at or after ``after``."""
        return next((tr for tr in self.trips if tr.t >= after - 1e-9), None)

    def logged(self, text: str, level: str | None = None) -> list[str]:
        """Log messages containing ``text`` (of ``level``, e.g. "ERROR", if given)."""
        return [m for _, lv, m in self.log if text in m and (level is None or lv == level)]

    # -- the safety properties, as arrays ----------------------------------------------
    def enable_of(self, safety: str) -> np.ndarray:
        """``safety.enable`` per tick as bools (never written counts as false)."""
        a = self.signals[f"{safety}.enable"][:, 0]
        return np.nan_to_num(a, nan=0.0) > 0.5

    def safe(self, safety: str) -> np.ndarray:
        """Per tick: every drive of every board ``safety`` enables gives zero current."""
        bus = self._need_bus()
        ok = np.ones(self.t.size, dtype=bool)
        for slave in self.enables.get(safety, []):
            ok &= np.all(bus.currents[slave] == 0.0, axis=1)
        return ok

    def outputs_after_disable(self, safety: str) -> np.ndarray:
        """Per tick k: the largest |current| [A] of the boards ``safety`` enables in tick
        k+1, where ``enable`` was false in tick k and the frame of k+1 arrived (else 0).
        The end-to-end property is that this is zero everywhere."""
        bus = self._need_bus()
        off = ~self.enable_of(safety)
        out = np.zeros(self.t.size)
        if self.t.size < 2:
            return out
        nxt_received = ~bus.lost[1:]
        for slave in self.enables.get(safety, []):
            peak = np.max(np.abs(bus.currents[slave]), axis=1)
            out[:-1] = np.maximum(out[:-1], np.where(off[:-1] & nxt_received, peak[1:], 0.0))
        return out

    def safe_state(self, safety: str) -> np.ndarray:
        """Per tick: the boards ``safety`` enables applied enable false (or an emergency
        line cut their power), and every brake of their plants holds."""
        bus = self._need_bus()
        off = np.ones(self.t.size, dtype=bool)
        for slave in self.enables.get(safety, []):
            off &= ~bus.enable[slave]
        return (off | bus.power_cut) & self.brakes_applied(safety)

    def brakes_applied(self, safety: str) -> np.ndarray:
        """Per tick: every brake of the plants ``safety``'s boards drive is engaged (true
        where those plants have no brakes)."""
        bus = self._need_bus()
        ok = np.ones(self.t.size, dtype=bool)
        for plant in bus.plants_of(self.enables.get(safety, [])):
            if plant in bus.brakes and bus.brakes[plant].size:
                ok &= np.all(bus.brakes[plant], axis=1)
        return ok

    def _need_bus(self) -> BusTrace:
        if self.bus is None:
            raise DeployerError("this recording has no bus trace (the script has no simulated "
                                "soem_master::SoemMasterComponent)")
        return self.bus


class _LogTap(logging.Handler):
    """Keeps every record of the run; passes on to the parent loggers' handlers only what
    the logger would have let through without the tap (so capturing stays quiet)."""

    def __init__(self, clock: Callable[[], float], sink: list, pass_level: int) -> None:
        super().__init__(logging.INFO)
        self.clock, self.sink, self.pass_level = clock, sink, pass_level

    def emit(self, record: logging.LogRecord) -> None:
        try:
            self.sink.append((self.clock(), record.levelname, record.getMessage()))
        except Exception:  # a log line must never break the run
            pass
        if record.levelno < self.pass_level:
            return
        parent = logging.getLogger("deployer").parent
        while parent is not None:
            for h in parent.handlers:
                if record.levelno >= h.level:
                    h.handle(record)
            parent = parent.parent if parent.propagate else None


class Scenario:
    """One deployment of ``script`` (and ``more_scripts``, run after it in one deployer
    named ``name``, as ``deployer NAME -s a.ops -s b.ops``), with scheduled inputs.

    ``sets``: property overrides, as the deployer's ``--set`` (they win over the
    script). ``record``: ports to record every tick (``"Comp.port"``); every Safety's
    ``enable`` is recorded too. ``seed``: the deployer's ``--seed``. The scripts are
    loaded (``deployer.Session.load``: each up to its top-level ``waitForInterrupt()``),
    then the scenario runs, then the rest of each script. Schedule inputs before ``run``.
    Actions and watches get the ``deployer.Session``.
    """

    def __init__(self, script: str | Path, *more_scripts: str | Path, sets: dict[str, Any] | None = None,
                 record: Iterable[str] = (), seed: int = 0, quiet: bool = True,
                 capture_log: bool = True, name: str = "Deployer") -> None:
        self.scripts = [script, *more_scripts]
        self.sets = dict(sets or {})
        self.record_ports = list(record)
        self.seed = seed
        self.quiet = quiet
        self.capture_log = capture_log
        self.name = name
        self._actions: list[tuple[float, Callable[[Any], None]]] = []
        self._faults: list[FaultSpec] = []
        self._topics_taken: set[str] = set()
        self._muted: list[str] = []
        self._watches: list[tuple[str, Callable[[Any], Any]]] = []
        self.run_obj: Any = None

    # -- inputs ------------------------------------------------------------------------
    def at(self, t: float, action: Callable[[Any], None] | str) -> Scenario:
        """At time ``t`` run ``action(session)`` (``session``: the ``deployer.Session``), or a
        script statement such as ``'Supervisor.StopBodyPart("base")'``."""
        if isinstance(action, str):
            stmt = action
            action = lambda session: session.statement(stmt)  # noqa: E731
        self._actions.append((float(t), action))
        return self

    def publish(self, t: float, topic: str, msg: Any) -> Scenario:
        """Publish ``msg`` on ``topic`` at ``t``; the script's own publishers of that topic
        are muted (the scenario takes the topic over)."""
        self._topics_taken.add(topic)
        return self.at(t, lambda run: run.engine.topics.publish(topic, msg))

    def publish_stream(self, topic: str, stream: Iterable[tuple[float, Any]]) -> Scenario:
        """Publish every ``(t, msg)`` of ``stream`` on ``topic`` (several at one t: a burst)."""
        self._topics_taken.add(topic)
        for t, msg in stream:
            self.publish(t, topic, msg)
        return self

    def watch(self, name: str, fn: Callable[[Any], Any]) -> Scenario:
        """Record ``fn(run)`` (a number, bool or vector) every tick as signal ``name``,
        e.g. ``sc.watch("idle", lambda run: run.engine.components["Supervisor"]
        .get_body_part_state("base") == "Idle")``."""
        self._watches.append((name, fn))
        return self

    def mute(self, port: str) -> Scenario:
        """Disconnect output ``port`` from everything it feeds (topics included)."""
        self._muted.append(port)
        return self

    def write(self, t: float, port: str, sample: Any) -> Scenario:
        """At ``t`` write ``sample`` into input ``port``, through a driver port connected
        to it at deployment (so the input must not be connected by the script)."""
        return self.at(t, lambda run: self._feed(run, port, sample))

    def dashboard(self, t: float, part: int, command: int | float) -> Scenario:
        """A dashboard command ``[part, command]`` on ``Supervisor.dashboardCmd`` at ``t``
        (START 22, STOP 23, RESET 24, HOMING 21, RESTART 0)."""
        return self.write(t, "Supervisor.dashboardCmd", np.array([float(part), float(command)]))

    def inject(self, kind: str | FaultSpec, target: str = "", start: float = 0.0, duration: float = 0.0,
               magnitude: float = math.nan) -> Scenario:
        """Schedule ``Soem.injectFault`` (a FaultSpec or its fields)."""
        f = kind if isinstance(kind, FaultSpec) else FaultSpec(kind, target, start, duration, magnitude)
        self._faults.append(f)
        return self

    def faults(self, schedule: Iterable[FaultSpec]) -> Scenario:
        """Schedule every fault of ``schedule``."""
        for f in schedule:
            self.inject(f)
        return self

    def press(self, line: str, t: float, duration: float) -> Scenario:
        """Press emergency ``line`` (``ebutton1``..) at ``t`` for ``duration`` s: the line
        reads pressed and, on SERGIO's bus, the amplifier power is cut meanwhile."""
        return self.inject("emergency_pressed", line, t, duration)

    # -- running -----------------------------------------------------------------------
    def run(self, duration: float) -> Recording:
        """Deploy, run ``duration`` simulated seconds, shut down; the recording holds every
        tick. Exceptions of components are recorded, not raised; a script error raises."""
        rec = Recording()
        rec.faults = list(self._faults)
        session = self._session(rec.output.append, duration)
        self.run_obj = session
        logger = logging.getLogger("deployer")
        saved_level, saved_propagate = logger.level, logger.propagate
        tap = _LogTap(session.engine.now, rec.log, logger.getEffectiveLevel()) if self.capture_log else None
        if tap is not None:
            logger.addHandler(tap)
            logger.propagate = False   # the tap passes on what would have been shown
            logger.setLevel(min(logger.getEffectiveLevel(), logging.INFO))
        probes: list[_Probe] = []
        session.on_run.append(lambda: probes.append(self._arm(session, rec)) if not probes else None)
        try:
            for path in self.scripts:
                session.load(path)
            session.run(duration)
        finally:
            try:
                session.close()
            finally:
                if tap is not None:
                    logger.removeHandler(tap)
                logger.setLevel(saved_level)
                logger.propagate = saved_propagate
        if probes:
            probes[0].finish(rec)
        rec.exceptions = list(session.engine.exceptions)
        rec.finish_reason = session.engine.finish_reason
        return rec

    def _session(self, out: Callable[[str], None], duration: float) -> Any:
        from deployer import Session
        session = Session(self.name, seed=self.seed, wait_duration=duration, out=out)
        for k, v in self.sets.items():
            session.set(k, v)
        return session

    def _arm(self, run: Any, rec: Recording) -> _Probe:
        engine = run.engine  # run: the deployer.Session
        for port in self._muted:
            p = run.deployer.find_port(port)
            p.sinks = [s for s in p.sinks if not hasattr(s, "publishers")]
            for topic in engine.topics.topics.values():
                if p in topic.publishers:
                    topic.publishers.remove(p)
            p.disconnect()
        for name in self._topics_taken:
            topic = engine.topics.topic(name)
            for pub in list(topic.publishers):
                if topic in pub.sinks:
                    pub.sinks.remove(topic)
                topic.publishers.remove(pub)
                log.info("scenario: %s no longer publishes on %s (the scenario took it over)",
                         pub.full_name, name)
        soem = _find_soem(engine)
        for f in self._faults:
            if soem is None:
                raise DeployerError("scenario: faults need a soem_master::SoemMasterComponent")
            soem.inject_fault(f.kind, f.target, f.start, f.duration, f.magnitude)
        for t, action in sorted(self._actions, key=lambda a: a[0]):
            engine.at(t, lambda a=action: self._guard(a, run))
        engine.invalidate()
        probe = _Probe(run, self.record_ports, soem, self._watches)
        engine.tick_hooks.append(probe.sample)
        return probe

    def _guard(self, action: Callable[[Any], None], run: Any) -> None:
        try:
            action(run)
        except DeployerError as exc:
            log.error("scenario: scheduled action at t=%.4f s failed: %s", run.engine.now(), exc)
            run.failures.append((run.engine.now(), getattr(action, "__name__", "action"), str(exc)))

    def _feed(self, run: Any, port: str, sample: Any) -> None:
        engine = run.engine
        driver = engine.components.get("ScenarioDriver")
        if driver is None:
            driver = engine.add(_ScenarioDriver("ScenarioDriver"))
        key = "feed_" + port.replace(".", "_")
        if key not in driver.ports:
            target = run.deployer.find_port(port)
            out = driver.add_output(key, target.type, size=target.size)
            connect(out, target, ConnPolicy())
            engine.invalidate()
        driver.ports[key].write(sample)

    def fault_kinds(self) -> dict[str, list[str]]:
        """The fault kinds and targets of the script's simulated bus (deploys it, runs
        nothing)."""
        session = self._session(lambda line: None, 0.0)
        session.deployer.on_wait = session.interpreter.on_wait = lambda: None
        try:
            for path in self.scripts:
                session.load(path)
            soem = _find_soem(session.engine)
            return soem.sim.fault_kinds() if soem is not None and soem.sim is not None else {}
        finally:
            session.close()


class _Probe:
    """The tick hook that samples ports, the bus and the safeties."""

    def __init__(self, run: Any, ports: list[str], soem: Any,
                 watches: list[tuple[str, Callable[[Any], Any]]] = ()) -> None:
        engine = run.engine
        self.engine = engine
        self.run = run
        self.watches = list(watches)
        self.safeties = [c for c in engine.components.values() if c.type_name == SAFETY_TYPE]
        self.tripping = [c for c in engine.components.values() if c.type_name in TRIPPING_TYPES]
        names = list(dict.fromkeys([*ports, *(f"{s.name}.enable" for s in self.safeties)]))
        self.ports = [(n, run.deployer.find_port(n)) for n in names]
        self.samples: dict[str, list[Any]] = {n: [] for n in [*names, *(w for w, _ in self.watches)]}
        self.times: list[float] = []
        self.tripped = {s.name: False for s in self.tripping}
        self.trips: list[Trip] = []
        self.soem = soem
        self.sim = soem.sim if soem is not None else None
        self.es030 = []
        if self.sim is not None:
            for i, s in enumerate(self.sim.slaves):
                if hasattr(s, "channel_currents") and hasattr(s, "spec") and hasattr(s.spec, "drives"):
                    self.es030.append((i, s))
        self.bus_rows: list[tuple] = []
        # read now: shutdown removes the slaves' ports, and their connections with them
        self.enables = {s.name: _enabled_slaves(s, soem) for s in self.safeties}

    def sample(self, t: float) -> None:
        self.times.append(t)
        for name, port in self.ports:
            self.samples[name].append(port_sample(port))
        for name, fn in self.watches:
            self.samples[name].append(fn(self.run))
        for s in self.tripping:
            tripped = bool(getattr(s, "tripped", False))
            if tripped and not self.tripped[s.name]:
                self.trips.append(Trip(t, s.name, getattr(s, "trip_reason", "")))
            self.tripped[s.name] = tripped
        sim = self.sim
        if sim is not None:
            act = sim.last_actuation
            applied = sim.commands[0]
            self.bus_rows.append((
                sim.last_lost, act.power_cut if act is not None else False,
                tuple(bool(applied[i][0]) for i, _ in self.es030),
                tuple(tuple(s.channel_currents) for _, s in self.es030),
                {n: tau.copy() for n, tau in act.torques.items()} if act is not None else {},
                {n: b.copy() for n, b in act.brakes.items()} if act is not None else {},
            ))

    def finish(self, rec: Recording) -> None:
        rec.t = np.array(self.times)
        n = rec.t.size
        for name, samples in self.samples.items():
            rec.signals[name], rec.columns[name] = _to_array(name, samples, n)
        rec.trips = self.trips
        rec.enables = dict(self.enables)
        if self.sim is None:
            return
        bus = BusTrace()
        rows = self.bus_rows
        bus.lost = np.array([r[0] for r in rows], dtype=bool)
        bus.power_cut = np.array([r[1] for r in rows], dtype=bool)
        for j, (_, s) in enumerate(self.es030):
            bus.enable[s.name] = np.array([r[2][j] for r in rows], dtype=bool)
            bus.currents[s.name] = np.array([r[3][j] for r in rows], dtype=float).reshape(len(rows), -1)
            bus.drive_targets[s.name] = [d.target for d in s.spec.drives]
        bus.target_plant = {name: t.plant for name, t in self.sim.spec.targets.items()}
        plants = rows[0][4].keys() if rows else []
        for p in plants:
            bus.torques[p] = np.array([r[4][p] for r in rows])
        for p in (rows[0][5].keys() if rows else []):
            bus.brakes[p] = np.array([r[5][p] for r in rows], dtype=bool)
        rec.bus = bus


def _to_array(name: str, samples: list[Any], n: int) -> tuple[np.ndarray, list[str]]:
    flat = [None if s is None else flatten(name, s) for s in samples]
    width = next((len(f) for f in flat if f), 1)
    cols = next(([c for c, _ in f] for f in flat if f), [name])
    out = np.full((n, width), np.nan)
    for k, f in enumerate(flat):
        if f and len(f) == width:
            out[k] = [v for _, v in f]
    return out, cols


def _enabled_slaves(safety: Any, soem: Any) -> list[str]:
    """The slaves whose ``enablePort`` the safety's ``enable`` output feeds."""
    if soem is None:
        return []
    port = safety.ports.get("enable")
    return [ch.input.path.split(".")[0] for ch in getattr(port, "channels", [])
            if ch.input.owner is soem and ch.input.name == "enablePort" and "." in ch.input.path]


def _find_soem(engine: Any) -> Any:
    for c in engine.components.values():
        if c.type_name == "soem_master::SoemMasterComponent" and getattr(c, "sim", None) is not None:
            return c
    return None


def ticks(start: float, stop: float, dt: float = 0.001) -> np.ndarray:
    """Tick times from ``start`` to ``stop`` (exclusive), for building input streams."""
    return np.arange(round(start / dt), round(stop / dt)) * dt


def first_true(mask: np.ndarray, t: np.ndarray, after: float = -math.inf) -> float | None:
    """The first time in ``t`` at or after ``after`` where ``mask`` is true, else None."""
    idx = np.flatnonzero(mask & (t >= after - 1e-9))
    return float(t[idx[0]]) if idx.size else None


__all__ = ["Scenario", "Recording", "BusTrace", "FaultSpec", "Trip", "ticks", "first_true"]
