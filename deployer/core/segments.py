"""A schedule split around its Python components: the runs of compiled components between
them are kernels called once a tick, with their state kept in the kernels' arrays.

When some component of a plan has no compilable step (a supervisor, a tracer, a user's
own), the plan is cut into items in data-flow order: runs of components that compile
(deployer/core/compiled.py), each a ``Segment``, and the Python entries between them,
run as ``Engine._run_plan`` runs them. A chunk of ticks packs every segment once, runs
the items tick by tick, and unpacks them at its end. What crosses a boundary crosses it
every tick, as the interpreted mode has it:

- a channel from a Python writer into a segment is handed to the kernel before its call
  when it holds new data (and an event port's trigger with it);
- an output of a segment that a Python component reads, that a recorder or topic taps
  (``port.sinks``) or that a tick hook reads (``tick_ports``), is written with
  ``OutputPort.write`` after the call, when the step wrote it; the tick hooks run at the
  end of each tick.

A Python component that may read or change other components (one with peers, or whose
class says ``reaches_peers = True``: a supervisor starts and stops them) has every segment
unpacked before its update and packed again after. A status code, a step that fails, a
size that changed or a component that left the Running state ends the chunk in its tick:
the segments are unpacked (a failing kernel's arrays first restored from the snapshot
taken before its call) and the rest of the tick runs interpreted.
"""
from __future__ import annotations

import logging
from typing import TYPE_CHECKING, Any

import numpy as np

from .component import NEVER
from .compiled import CompiledPlan, Plan, component_refusal, handle_status, sample_width
from .kernel_cache import CompileFailed
from .lifecycle import State

if TYPE_CHECKING:
    from .engine import Engine

log = logging.getLogger("deployer")


class Stale(Exception):
    """A sample or a size no longer fits the segment's layout."""


class Segment:
    """A run of compiled components of the plan, from its entry ``start`` on."""

    def __init__(self, plan: Plan, start: int) -> None:
        self.start = start
        self.stop = start + len(plan)
        self.compiled = cp = CompiledPlan(plan)
        lay = cp.layout
        self.components = lay.comps
        #: readers in this segment of an event port fed from outside: their trigger is
        #: Python's until the call
        self.mailboxes = [(lay.index[id(ch.input.owner)], ch.input.owner) for ch, _, _ in lay.external
                          if ch.input.event]
        self.outside = [(i, j, port) for i, outs in enumerate(lay.outputs) for j, port in enumerate(outs)
                        if any(id(ch.input.owner) not in lay.index for ch in port.channels)]
        self.boundary: list[tuple[Any, Any, int, slice]] = []
        #: readers in this segment of its boundary outputs: ``write`` triggers them on the
        #: Python side, where the kernel already has
        self.echoes: list[Any] = []
        #: writers whose boundary write raised in a tap, in the last tick: their update
        #: failed, as interpreted, once the segments are unpacked
        self.tap_failed: list[tuple[Any, Exception]] = []
        self._external = [(ch, c, int(span.start), int(span.stop)) for ch, c, span in lay.external]
        self._snap_floats = np.zeros_like(cp.floats)
        self._snap_flags = np.zeros_like(cp.flags)
        self._snap_wrote = np.zeros_like(cp.wrote)

    def pack(self, surface: Any = None, sampled: set[int] = frozenset()) -> bool:  # type: ignore[assignment]
        """The arrays from the components; False when a size no longer fits. ``surface``
        writes every segment back when one of them is asked for a lifecycle transition;
        the outputs in ``sampled`` (ids) are written every tick, for the tick hooks."""
        cp = self.compiled
        if not cp.pack():
            return False
        for comp in self.components:
            comp._surface = surface
        lay = cp.layout
        spots = {(i, j) for i, j, _ in self.outside}
        spots |= {(i, j) for i, outs in enumerate(lay.outputs) for j, port in enumerate(outs)
                  if port.sinks or id(port) in sampled}
        self.boundary = [(lay.comps[i], lay.outputs[i][j], lay.outs[i] + j, lay.held[i][j])
                         for i, j in sorted(spots)]
        self.echoes = [ch.input.owner for _, port, _, _ in self.boundary for ch in port.channels
                       if ch.input.event and id(ch.input.owner) in lay.index]
        return True

    def unpack(self) -> None:
        self.compiled.unpack()
        for comp in self.components:
            comp._surface = None

    def tick(self, k: int) -> tuple[int, int]:
        """One tick of the kernel: (the component that returned a status or -1, the code).
        Raises Stale when a sample from outside has another size than the layout's."""
        cp = self.compiled
        new, O = cp.new, cp.O
        for ch, c, a, b in self._external:
            if ch.new:
                value = ch.value
                size = sample_width(value)
                if size != b - a:
                    raise Stale(f"{ch.input.full_name}: a sample of {size} values")
                O[a:b] = value
                new[c] = True
                ch.new = False
        trig = cp.trig
        for i, comp in self.mailboxes:
            if comp._triggered:
                trig[i] = True
                comp._triggered = False
        np.copyto(self._snap_floats, cp.floats)
        np.copyto(self._snap_flags, cp.flags)
        np.copyto(self._snap_wrote, cp.wrote)
        _, stopped, code = cp.call(k, 1)
        wrote = cp.wrote
        for comp, port, w, span in self.boundary:
            if wrote[w]:
                wrote[w] = False
                try:
                    port.write(comp.output_sample(port, O[span]))
                except Exception as exc:  # noqa: BLE001 - a tap (recorder, topic) failed
                    self.tap_failed.append((comp, exc))
        for comp in self.echoes:
            comp._triggered = False
        return int(stopped), int(code)

    def restore(self) -> None:
        """The arrays as before the last call (it raised)."""
        cp = self.compiled
        np.copyto(cp.floats, self._snap_floats)
        np.copyto(cp.flags, self._snap_flags)
        np.copyto(cp.wrote, self._snap_wrote)


def tick_ports(hooks: list[Any]) -> set[int] | None:
    """The ids of the output ports the engine's tick hooks read, or None when one of them
    may read anything. A hook says what it reads by its object's ``tick_ports()`` (a
    Reporter: the recorded ports); those are written every tick, as interpreted."""
    out: set[int] = set()
    for hook in hooks:
        owner = getattr(hook, "__self__", None)
        ports = getattr(owner, "tick_ports", None)
        if ports is None:
            return None
        out.update(id(p) for p in ports())
    return out


def reaches(comp: Any) -> bool | str:
    """Whether the update of ``comp`` may touch other components: True, False, or
    "lifecycle" (TaskContext.reaches_peers)."""
    declared = type(comp).reaches_peers
    return bool(comp.peers) if declared is None else declared


def _live(comp: Any) -> bool:
    return comp.state is State.Running and comp._wake_tick == NEVER


class Split:
    """The plan cut into segments and Python entries (see the module's docstring). Its
    segments are kept from chunk to chunk while their components stay as they were."""

    def __init__(self, engine: "Engine", plan: Plan) -> None:
        self.engine = engine
        self.plan = plan
        self.static = [component_refusal(c, slaves) for c, _, slaves, _ in plan]
        self.failed: set[int] = set()          # entries whose segment did not compile or failed
        self._segments: dict[tuple[int, int], Segment] = {}
        self._fused: dict[tuple[int, int], Any] = {}
        self._packed = False
        self._current: list[Segment] = []

    def compilable(self) -> bool:
        """Whether any entry may run compiled at all."""
        return any(not why for why in self.static)

    def _items(self) -> list[Any]:
        """In plan order, for the components' states now: segments, runs of Python
        entries as (start, stop, their fused tick), and the entry of each Python component
        that reaches others, alone. One that reaches them by their lifecycle only runs
        with the others: a lifecycle operation writes every segment back itself."""
        items: list[Any] = []
        kind, first = None, 0
        for idx in range(len(self.plan) + 1):
            comp = self.plan[idx][0] if idx < len(self.plan) else None
            if comp is None:
                now = "end"
            elif not self.static[idx] and idx not in self.failed and _live(comp):
                now = "kernel"
            else:
                how = reaches(comp)
                now = "reaching" if how and how != "lifecycle" else "python"
            if now == kind and now != "reaching":
                continue
            if kind == "kernel":
                items.append(self._segment(first, idx))
            elif kind == "python":
                if (first, idx) not in self._fused:   # the run as the interpreted tick has it
                    from .engine import _fuse       # the engine imports this module
                    self._fused[(first, idx)] = _fuse(self.plan[first:idx])
                items.append((first, idx, self._fused[(first, idx)]))
            elif kind == "reaching":
                items.append(first)
            kind, first = now, idx
        return items

    def _segment(self, a: int, b: int) -> Segment:
        seg = self._segments.get((a, b))
        if seg is None:
            try:
                seg = self._segments[(a, b)] = Segment(self.plan[a:b], a)
            except Exception:
                self.failed.update(range(a, b))
                raise
        return seg

    def run(self, k0: int, ticks: int) -> int:
        """Up to ``ticks`` ticks from tick ``k0``; the number run (0: none, the tick runs
        interpreted). Ends early at a status code, a failure, a change of the schedule,
        a finish request, or a statement asked for during the chunk."""
        e = self.engine
        try:
            items = self._items()
        except CompileFailed as exc:        # those components go on interpreted (self.failed)
            if not exc.again:
                log.warning("%s; those components run interpreted", str(exc).strip().splitlines()[0])
            return 0
        segments = [it for it in items if isinstance(it, Segment)]
        if not segments or not self._pack(segments):
            return 0
        clock, plan = e.clock, self.plan
        scheduled = e._scheduled[0] if e._scheduled else None
        done = 0
        hooks = e.tick_hooks
        try:
            while done < ticks:
                k = k0 + done
                t = clock.now()
                rest = self._tick(k, items, segments)
                if rest is not None:          # the chunk ended inside this tick
                    e._run_plan(k, rest)
                    for hook in hooks:
                        hook(t)
                    clock.tick += 1
                    return done + 1
                for hook in hooks:            # what they read was written this tick
                    hook(t)
                clock.tick += 1
                done += 1
                if e.finish_reason or e._plan is not plan or e._calls or \
                        (e._scheduled[0] if e._scheduled else None) is not scheduled:
                    break
        finally:
            if self._packed:
                self._unpack(segments)
        return done

    def _tick(self, k: int, items: list[Any], segments: list[Segment]) -> int | None:
        """One tick of the items; None, or the plan entry from which the rest of the tick
        runs interpreted (every segment unpacked)."""
        e = self.engine
        for item in items:
            if type(item) is tuple:
                item[2](k)
                # one of them called a compiled component's lifecycle operation, which
                # wrote every segment back
                if not self._packed and not self._resume(segments):
                    return item[1]
                continue
            if type(item) is int:
                comp, stride, _, _ = self.plan[item]
                if comp._triggered or (stride and k % stride == 0) or k >= comp._wake_tick:
                    self._unpack(segments)
                    e._run_plan(k, item, item + 1)
                    if not self._resume(segments):
                        return item + 1
                continue
            try:
                stopped, code = item.tick(k)
            except Stale:
                self._unpack(segments)
                return item.start
            except Exception as exc:  # noqa: BLE001 - as before the call, then interpreted
                item.restore()
                self._unpack(segments)
                self.failed.update(range(item.start, item.stop))
                first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
                log.warning("the compiled components %s failed (%s: %s); they go on interpreted",
                            ", ".join(c.name for c in item.components), type(exc).__name__, first)
                return item.start
            if stopped >= 0:
                self._unpack(segments)
                self._tap_failures(item)
                handle_status(item.components[stopped], code)
                return item.start + stopped + 1
            if item.tap_failed:
                self._unpack(segments)
                self._tap_failures(item)
                return item.stop
        return None

    @staticmethod
    def _tap_failures(seg: Segment) -> None:
        for comp, exc in seg.tap_failed:
            comp._update_failed(exc)
        seg.tap_failed.clear()

    def _resume(self, segments: list[Segment]) -> bool:
        """Pack every segment again after a write-back; False (left unpacked) when one of
        their components left Running or asked for a wake-up, or a size no longer fits."""
        return all(_live(c) for seg in segments for c in seg.components) and self._pack(segments)

    def _pack(self, segments: list[Segment]) -> bool:
        """Pack every segment; False (all left unpacked) when one no longer fits its
        layout, which is then made again at the next chunk."""
        self._current = segments
        sampled = tick_ports(self.engine.tick_hooks) or set()
        for n, seg in enumerate(segments):
            if not seg.pack(self._surface_all, sampled):
                for other in segments[:n]:
                    other.unpack()
                del self._segments[(seg.start, seg.stop)]
                self._packed = False
                return False
        self._packed = True
        return True

    def _surface_all(self) -> None:
        """Every segment written back (a lifecycle transition of one of their components)."""
        if self._packed:
            self._unpack(self._current)

    def _unpack(self, segments: list[Segment]) -> None:
        for seg in segments:
            seg.unpack()
        self._packed = False
