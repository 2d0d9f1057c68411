"""The execution engine: one deterministic schedule for every activity of a deployment.

Each base tick (the gcd of all periods) the components run once, in data-flow order
computed from the connection graph, so an event chain started by a 1 kHz reader
completes within that tick. A periodic component runs when its period divides the tick;
an event-driven one when an event port received data earlier in the same tick (or
since it last ran); a slave right after its master.
"""
from __future__ import annotations

import logging
import math
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import networkx as nx

from .activity import Activity
from .clock import RealtimeClock, SimClock
from .compiled import jit_wanted
from .runner import KernelRunner
from .component import NEVER, TaskContext
from .errors import ScheduleError, Terminated
from .lifecycle import State
from .profile import Profile
from .realtime import realtime_process, requested_priority
from .specialise import specialise
from .topics import TopicBus

log = logging.getLogger("deployer")

_RUNNING, _RUNTIME_ERROR = State.Running, State.RunTimeError


@dataclass(order=True)
class _Scheduled:
    time: float
    seq: int
    action: Callable[[], None] = field(compare=False)


class Engine:
    """Owns the components, the clock, the topic bus and the schedule."""

    def __init__(self, realtime: bool = False, fused: bool = True, jit: bool | None = None) -> None:
        self.components: dict[str, TaskContext] = {}
        #: Run the schedule as one generated function (the default) or as the plain loop
        #: over the plan; both make the same calls in the same order.
        self.fused = fused
        #: Run a schedule of compilable steps as one numba kernel (deployer/core/compiled.py);
        #: default: unless DEPLOYER_NO_JIT is set. ``jit_refusal`` says why it did not.
        self.jit = jit_wanted() if jit is None else jit
        self.kernels = KernelRunner(self)
        self._tick: Callable[[int], None] | None = None
        self.clock: SimClock = RealtimeClock() if realtime else SimClock()
        self.topics = TopicBus()
        self.exceptions: list[tuple[float, str, str]] = []
        self.finish_reason = ""
        #: The KeyboardInterrupt (or SIGTERM) that ended a run, if one did.
        self.interrupted: KeyboardInterrupt | None = None
        self.tick_hooks: list[Callable[[float], None]] = []
        self._scheduled: list[_Scheduled] = []
        self._calls: deque[Callable[[], None]] = deque()  # call_soon: from other threads
        self._seq = 0
        self._plan: list[tuple[TaskContext, int, list[TaskContext], bool]] | None = None
        self.base_dt_ns = 1_000_000
        self._reported_cuts: list[str] = []
        self.seed = 0  # the run's seed: random sources and simulations derive theirs from it
        self.profile: Profile | None = None  # see start_profile
        #: The simulated time a component announced the run will end at (a trajectory
        #: player, say), for an ETA; None when unknown.
        self.expected_end: float | None = None
        #: Files the deployment writes -> whether one was there before (deployer.core.files).
        self.files: dict[str, bool] = {}

    # -- membership --------------------------------------------------------------------
    def add(self, comp: TaskContext) -> TaskContext:
        """Make ``comp`` part of this engine (non-periodic until given an activity)."""
        comp.engine = self
        if comp.activity is None:
            comp.activity = Activity()
        self.components[comp.name] = comp
        self.invalidate()
        return comp

    def remove(self, name: str) -> None:
        """Take a component out (its ports are disconnected)."""
        comp = self.components.pop(name)
        for port in comp.all_ports():
            port.disconnect()
        comp.engine = None
        self.invalidate()

    def set_activity(self, comp: TaskContext, activity: Activity) -> None:
        """Give ``comp`` an activity (allowed while not running, as in RTT)."""
        if comp.is_running:
            raise ScheduleError(f"{comp.name}: cannot change the activity of a running component")
        comp.activity = activity
        self.invalidate()

    def start_profile(self) -> Profile:
        """Time every component's turn from the next tick on (``deployer --profile``);
        the schedule is the fused one, whatever ``fused`` says."""
        self.profile = Profile()
        self.invalidate()
        return self.profile

    def invalidate(self) -> None:
        """Forget the schedule; it is rebuilt before the next tick."""
        self._plan = None
        self.kernels.forget()

    # -- schedule ----------------------------------------------------------------------
    def dataflow_graph(self) -> nx.DiGraph:
        """Edges writer -> reader for every connection that orders the schedule; an
        edge's ``event`` attribute says whether it ends in an event port."""
        g = nx.DiGraph()
        g.add_nodes_from(self.components)
        for comp in self.components.values():
            for port in comp.all_ports():
                if port.direction != "out":
                    continue
                readers = [ch for ch in port.channels if not ch.policy.is_buffer]
                for topic in port.sinks:
                    readers.extend(ch for ch in getattr(getattr(topic, "port", None), "channels", [])
                                   if not ch.policy.is_buffer)
                for ch in readers:
                    target = ch.input.owner
                    if target is comp or not getattr(target, "feedthrough", True):
                        continue
                    if target.name in self.components:
                        event = ch.input.event or g.get_edge_data(comp.name, target.name, {}).get("event", False)
                        g.add_edge(comp.name, target.name, event=event,
                                   port=ch.input.full_name if not event else "")
            if comp.activity is not None and comp.activity.slave and comp.activity.master:
                g.add_edge(comp.activity.master, comp.name, event=True, port="")
        return g

    def schedule_graph(self) -> nx.DiGraph:
        """The data-flow graph with feedback cut where Orocos would delay it.

        Inside a cycle, a connection into a polled (non-event) input port is read as
        the value of the previous tick, as on the real robot (e.g. Safety.enable ->
        Controller.enable); those edges are dropped. A cycle of event ports only would
        retrigger itself forever: that is an algebraic loop, and an error.
        """
        g = self.dataflow_graph()
        cut = []
        for scc in nx.strongly_connected_components(g):
            if len(scc) < 2:
                continue
            for a, b, data in list(g.subgraph(scc).edges(data=True)):
                if not data["event"]:
                    g.remove_edge(a, b)
                    cut.append((a, b, data))
        try:
            cycle = nx.find_cycle(g)
        except nx.NetworkXNoCycle:
            late = []
            for a, b, data in cut:  # keep every polled edge the order can still honour
                g.add_edge(a, b, **data)
                if nx.has_path(g, b, a):
                    g.remove_edge(a, b)
                    late.append(data["port"])
            if late and late != self._reported_cuts:
                self._reported_cuts = late
                log.info("%s close%s a feedback loop, so %s the value of the previous tick "
                         "(one period late, as on the real robot, where each component runs "
                         "in turn)", ", ".join(sorted(late)), "s" if len(late) == 1 else "",
                         "it reads" if len(late) == 1 else "each reads")
            return g
        names = [a for a, _ in cycle] + [cycle[0][0]]
        raise ScheduleError(
            "algebraic loop: " + " -> ".join(names)
            + "; break it with a BUFFER connection, a polled (non-event) input or a component "
              "without direct feedthrough")

    def check_loops(self) -> None:
        """Raise ScheduleError naming the components of an algebraic loop, if any."""
        self.schedule_graph()

    def order(self) -> list[str]:
        """Component names in data-flow order (ties broken by deployment order)."""
        index = {name: i for i, name in enumerate(self.components)}
        return list(nx.lexicographical_topological_sort(self.schedule_graph(), key=index.__getitem__))

    def _build_plan(self) -> None:
        periods = [c.activity.period for c in self.components.values()
                   if c.activity and c.activity.period > 0 and not c.activity.slave]
        ns = [max(1, round(p * 1e9)) for p in periods]
        self.base_dt_ns = math.gcd(*ns) if ns else 1_000_000
        if self.clock.tick == 0:
            self.clock.dt_ns = self.base_dt_ns
        elif self.clock.dt_ns != self.base_dt_ns:
            # keep simulated time continuous across a change of base tick, and the
            # components' wake-ups (wake_after) at the same times
            old_dt, t_ns = self.clock.dt_ns, self.clock.tick * self.clock.dt_ns
            self.clock.dt_ns = self.base_dt_ns
            self.clock.tick = -(-t_ns // self.base_dt_ns)
            for c in self.components.values():
                if c._wake_tick != NEVER:
                    c._wake_tick = -(-c._wake_tick * old_dt // self.base_dt_ns)
        slaves: dict[str, list[TaskContext]] = {}
        for c in self.components.values():
            if c.activity.slave and c.activity.master:
                slaves.setdefault(c.activity.master, []).append(c)
        plan = []
        for name in self.order():
            c = self.components[name]
            act = c.activity
            if act.slave:
                continue
            stride = max(1, round(act.period * 1e9 / self.base_dt_ns)) if act.period > 0 else 0
            plan.append((c, stride, slaves.get(name, []), type(c).step is TaskContext.step))
        self._plan = plan
        self._tick = None     # generated at the first interpreted tick (a compiled run has none)

    def tick_period(self) -> float:
        """The base tick in seconds (the gcd of the periods), scheduling first if needed."""
        if self._plan is None:
            self._build_plan()
        return self.clock.dt

    # -- running -----------------------------------------------------------------------
    def now(self) -> float:
        """The current simulated (or nominal real) time in seconds."""
        return self.clock.now()

    def at(self, t: float, action: Callable[[], None]) -> None:
        """Run ``action`` at the start of the first tick at or after time ``t``."""
        self._seq += 1
        self._scheduled.append(_Scheduled(t, self._seq, action))
        self._scheduled.sort()

    def call_soon(self, fn: Callable[[], None]) -> None:
        """Run ``fn`` at the start of the next tick, in the engine's thread: how another
        thread (a live console) reads and changes a running deployment safely."""
        self._calls.append(fn)

    def step(self) -> None:
        """Run one base tick."""
        if self._plan is None:
            self._build_plan()
        clock = self.clock
        if clock.realtime:
            clock.wait_for_tick()
        calls = self._calls
        while calls:
            calls.popleft()()
            if self._plan is None:
                self._build_plan()
        t = clock.now()
        scheduled = self._scheduled
        while scheduled and scheduled[0].time <= t + 1e-12:
            scheduled.pop(0).action()
            if self._plan is None:
                self._build_plan()
        k = clock.tick
        prof = self.profile
        t0 = time.perf_counter_ns() if prof is not None else 0
        if self.fused or prof is not None:
            if self._tick is None:
                self._tick = _fuse(self._plan, prof)  # type: ignore[arg-type]
            self._tick(k)
        else:
            self._run_plan(k)
        for hook in self.tick_hooks:
            hook(t)
        if prof is not None:
            prof.tick_ns += time.perf_counter_ns() - t0
            prof.ticks += 1
        clock.tick += 1

    @property
    def jit_refusal(self) -> str:
        """Why the last chunk did not run compiled ("" when it did)."""
        return self.kernels.refusal if self.jit else "the compiled mode is off (--no-jit)"

    def _run_plan(self, k: int, start: int = 0, stop: int | None = None) -> None:
        """The plain schedule: one pass over the plan (``_fuse`` generates the same), from
        its entry ``start`` on (the rest of a tick a compiled chunk stopped in) to ``stop``
        (a run of Python components between compiled ones)."""
        # TaskContext.step inlined for components that keep it (the hot loop of every
        # run); State members are singletons, so ``is`` is the exact test
        for comp, stride, slaves, inline in self._plan[start:stop]:  # type: ignore[index]
            if comp._triggered or (stride and k % stride == 0) or k >= comp._wake_tick:
                comp._triggered = False
                comp._wake_tick = NEVER
                state = comp.state
                if state is _RUNNING:
                    if inline:
                        try:
                            comp.update_hook()
                        except Exception as exc:
                            comp._update_failed(exc)
                    else:
                        comp.step()
                elif state is _RUNTIME_ERROR:
                    comp.step()
                else:
                    continue
                for s in slaves:
                    if s.state is _RUNNING or s.state is _RUNTIME_ERROR:
                        s.step()

    def run(self, duration: float | None = None, progress: Any = None) -> str:
        """Run ticks until ``duration`` simulated seconds passed, a component asked to
        finish, or Ctrl-C; return why it ended. ``progress``: an object with
        ``update(sim_time, end)`` (deployer/progress.py), called every 100 ticks. On the
        wall clock the process first asks for what the real-time activities need
        (``realtime.realtime_process``)."""
        self.finish_reason = ""
        if self._plan is None:
            self._build_plan()
        if not self.clock.realtime:
            return self._run(duration, progress)
        wanted = requested_priority(c.activity for c in self.components.values() if c.activity)
        with realtime_process(wanted) as setup:
            self.clock.setup = setup
            return self._run(duration, progress)

    def _run(self, duration: float | None, progress: Any) -> str:
        end = None if duration is None else self.now() + duration
        clock = self.clock
        try:
            while not self.finish_reason:
                if end is not None and self.now() >= end - 1e-12:
                    self.finish_reason = f"duration of {duration:g} s reached"
                    break
                before = clock.tick
                if not (self.jit and self.kernels.run(end)):
                    self.step()
                if progress is not None and clock.tick // 100 != before // 100:
                    progress.update(self.now(), end if end is not None else self.expected_end)
        except KeyboardInterrupt as exc:    # Ctrl-C, or SIGTERM as the deployer command raises it
            self.interrupted = exc
            self.finish_reason = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
        finally:
            if progress is not None:
                progress.close()
        return self.finish_reason

    def request_finish(self, who: str, reason: str = "") -> None:
        """Ask the engine to end the run after the current tick."""
        self.finish_reason = f"{who} finished" + (f": {reason}" if reason else "")

    # -- notifications from components -------------------------------------------------
    def on_started(self, comp: TaskContext) -> None:
        """A component entered Running."""

    def report_exception(self, comp: TaskContext, message: str) -> None:
        """A component entered Exception: report it once; the rest keeps running."""
        self.exceptions.append((self.now(), comp.name, message))
        log.error("t=%.4f s: component %s entered the Exception state: %s", self.now(), comp.name, message)

    def report_failure(self, comp: TaskContext, message: str) -> None:
        """A component failed at something it could not take back (a file it could not
        write) without leaving its state: the run's summary names it, the exit status is 1."""
        self.exceptions.append((self.now(), comp.name, message))
        log.error("t=%.4f s: %s: %s", self.now(), comp.name, message)

    def shutdown(self) -> None:
        """Stop and clean up every component (reverse deployment order)."""
        for comp in reversed(list(self.components.values())):
            if comp.is_running:
                comp.stop()
        for comp in reversed(list(self.components.values())):
            if comp.state == State.Stopped:
                comp.cleanup()


def _fuse(plan: list[tuple[TaskContext, int, list[TaskContext], bool]],
          profile: Profile | None = None) -> Callable[[int], None]:
    """Compile the plan into one straight-line function of the tick count: ``_run_plan``
    unrolled, each component a constant of the function, a period of one tick without
    its test, each update hook with its port statements specialised to the connections
    (``specialise``). The same work in the same order, so the same results. With a
    ``profile``, each component's turn is timed into it."""
    # Only generated names (c0, h0, ...) and integers go into the source: a component's
    # name is script text, and script text is never compiled (a name with a newline
    # would otherwise be code). The names are in env, for a debugger.
    env: dict[str, object] = {"RUN": _RUNNING, "RTE": _RUNTIME_ERROR, "NS": time.perf_counter_ns,
                              "NEVER": NEVER}
    lines = ["def _tick(k):"]
    for i, (comp, stride, slaves, inline) in enumerate(plan):
        c = f"c{i}"
        env[c] = comp
        lines.append(f"    # component {i} of the plan")
        start = len(lines)
        pad = "        "
        if stride == 1:
            pad = "    "
        elif stride:
            lines.append(f"    if {c}._triggered or k % {int(stride)} == 0 or k >= {c}._wake_tick:")
        else:
            lines.append(f"    if {c}._triggered or k >= {c}._wake_tick:")
        lines.append(f"{pad}{c}._triggered = False")
        lines.append(f"{pad}{c}._wake_tick = NEVER")
        lines.append(f"{pad}st = {c}.state")
        if inline:
            hook = specialise(comp)
            call = f"{c}.update_hook()"
            if hook is not None:
                env[f"h{i}"] = hook
                call = f"h{i}()"
            lines += [f"{pad}if st is RUN:", f"{pad}    try:", f"{pad}        {call}",
                      f"{pad}    except Exception as exc:", f"{pad}        {c}._update_failed(exc)",
                      f"{pad}elif st is RTE:", f"{pad}    {c}.step()"]
        else:
            lines += [f"{pad}if st is RUN or st is RTE:", f"{pad}    {c}.step()"]
        if slaves:
            lines.append(f"{pad}if st is RUN or st is RTE:")
            for j, s in enumerate(slaves):
                env[f"s{i}_{j}"] = s
                lines.append(f"{pad}    if s{i}_{j}.state is RUN or s{i}_{j}.state is RTE:")
                lines.append(f"{pad}        s{i}_{j}.step()")
        if profile is not None:
            env[f"p{i}"] = profile.entry(comp.name)
            body = start + (0 if stride == 1 else 1)
            lines.insert(body, f"{pad}t0 = NS()")
            lines += [f"{pad}p{i}[0] += NS() - t0", f"{pad}p{i}[1] += 1"]
    lines.append("    return None")
    exec(compile("\n".join(lines), "<fused schedule>", "exec"), env)
    return env["_tick"]  # type: ignore[return-value]
