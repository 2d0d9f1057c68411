"""The whole schedule as one numba kernel that runs many ticks per call.

When every component of a plan is a KernelComponent (deployer/core/kernel.py), the
engine generates one function: per tick, in data-flow order, each step function
inlined, each port's sample a slice of one float64 array, each FlowStatus an integer,
exactly as ``Engine._run_plan`` does it with the components' interpreted
``update_hook``: a step gets fresh zeros for its outputs and a fresh copy of each
input's last sample (at the reader's width, zeros beyond the writer's), a DATA
connection delivers NewData once per write, an event port triggers its component within
the tick, a periodic one runs when its period divides the tick.

Python packs the components' attributes and ports into the arrays before a chunk of
ticks and unpacks them after, so between chunks everything (properties, operations,
``--at`` statements, the console) sees and changes the same values as interpreted (the
chunks: deployer/core/runner.py). A step's status code ends the chunk at once. Indexing
is bounds-checked: a step that fails, or does not compile, leaves the Python side as it
was before the chunk, and the schedule goes on interpreted, where the failing
component's update fails by the usual rule.

What does not compile yet runs interpreted, whole: a component without a step (or with
an update hook of its own), a slave, a buffer connection, a port that a recorder or
topic taps, a pending ``wake_after``, the wall clock. ``Engine.jit_refusal`` says why.
The generated source holds only generated names and integers, never script text; it is
cached on disk (deployer/core/kernel_cache.py).
"""
from __future__ import annotations

import importlib.util
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from .component import NEVER, TaskContext
from .errors import LifecycleError
from .kernel import KERNEL_TYPES, KernelComponent, step_of
from .kernel_cache import load
from .lifecycle import State
from .ports import InputPort, OutputPort
from .samples import conform

#: Environment variable that turns the compiled mode off, as ``--no-jit`` does.
NO_JIT_ENV = "DEPLOYER_NO_JIT"

Plan = list[tuple[Any, int, list[Any], bool]]


def jit_wanted() -> bool:
    """False when the environment asks for the interpreted mode."""
    return os.environ.get(NO_JIT_ENV, "").strip().lower() in ("", "0", "false", "no")


def numba_available() -> bool:
    """True when numba can be imported."""
    return importlib.util.find_spec("numba") is not None


def live_refusal(plan: Plan) -> str:
    """Why the components' states or taps keep this plan from running as one kernel now
    ("" if nothing does): a recorder, a topic or a wake-up may come at any time."""
    for comp, _, _, _ in plan:
        if comp.state is not State.Running:
            return f"{comp.name} is {comp.state.name}, not Running"
        if comp._wake_tick != NEVER:
            return f"{comp.name} asked for a wake-up"
        for port in comp.kernel_outputs():
            if port.sinks:
                return f"{port.full_name} is recorded or published"
    return ""


def refusal(plan: Plan) -> str:
    """Why the shape of this plan keeps it from running as one kernel ("" if nothing does):
    it holds until the schedule changes."""
    members = {id(c) for c, _, _, _ in plan}
    for comp, _, slaves, _ in plan:
        if not isinstance(comp, KernelComponent) or step_of(type(comp)) is None:
            return f"{comp.name} ({comp.type_name}) has no compilable step"
        kind = type(comp)
        if kind.update_hook is not KernelComponent.update_hook or kind.step is not TaskContext.step:
            return f"{comp.name} ({comp.type_name}) has an update of its own beside its step"
        try:
            for port in comp.kernel_inputs() + comp.kernel_outputs():
                comp.port_size(port)
        except LifecycleError as exc:
            return str(exc)
        if slaves:
            return f"{comp.name} has slaves"
        for port in comp.kernel_inputs():
            if port.type not in KERNEL_TYPES:
                return f"{port.full_name} carries {port.type}"
            if len(port.channels) > 1:
                return f"{port.full_name} has {len(port.channels)} connections"
            for ch in port.channels:
                if ch.queue is not None:
                    return f"{port.full_name} has a buffer connection"
                if id(ch.output.owner) not in members:
                    return f"{port.full_name} is fed from outside the schedule"
        for port in comp.kernel_outputs():
            if port.type not in KERNEL_TYPES:
                return f"{port.full_name} carries {port.type}"
            if any(ch.queue is not None or id(ch.input.owner) not in members for ch in port.channels):
                return f"{port.full_name} feeds a buffer or a component outside the schedule"
    if not numba_available():
        return "numba is not installed"
    return ""


@dataclass
class _Layout:
    """Where everything lies in the kernel's flat arrays (slices baked into the code): the
    parameters P, the state X, the flows F (and ``seen``), the samples the steps see B,
    and each input's last sample L, kept at its writer's width as ``port.last`` is."""

    comps: list[KernelComponent]
    strides: list[int]
    inputs: list[list[InputPort]]
    outputs: list[list[OutputPort]]
    channel_of: dict[int, int]              # id(Channel) -> index into ``new``
    source_of: dict[int, tuple[int, int]]   # id(InputPort) -> (component, output) feeding it
    index: dict[int, int]                   # id(component) -> its place in the plan
    params: list[slice]
    state: list[slice]
    ports: list[list[slice]]                # per component, into B: inputs then outputs
    last: list[list[slice]]                 # per component, into L: its inputs
    held: list[list[slice]]                 # per component, into O: its outputs' last samples
    flows: list[int]                        # per component: its first entry in F and seen
    outs: list[int]                         # per component: its first output in ``wrote``
    n_flows: int                            # the size of F and seen
    n_outs: int                             # the size of wrote
    sizes: list[tuple[int, ...]]            # per component: P, X and port sizes (staleness)
    buffer: int                             # the size of B
    lasts: int                              # the size of L
    helds: int                              # the size of O


def _sizes(comp: KernelComponent, params: np.ndarray, state: np.ndarray) -> tuple[int, ...]:
    """What the layout is generated for: the sizes of P, X and each port's array."""
    ports = comp.kernel_inputs() + comp.kernel_outputs()
    return (params.size, state.size, *(comp.port_size(p) for p in ports))


def _layout(plan: Plan) -> _Layout:
    comps = [c for c, _, _, _ in plan]
    inputs = [c.kernel_inputs() for c in comps]
    outputs = [c.kernel_outputs() for c in comps]
    channel_of: dict[int, int] = {}
    source_of: dict[int, tuple[int, int]] = {}
    for i, outs in enumerate(outputs):
        for j, port in enumerate(outs):
            for ch in port.channels:
                channel_of[id(ch)] = len(channel_of)
                source_of[id(ch.input)] = (i, j)
    sizes = [_sizes(c, c.pack_params(), c.pack_state()) for c in comps]
    params, state, ports, flows = [], [], [], []
    at_p = at_x = at_b = at_f = 0
    for comp, size in zip(comps, sizes):
        n_p, n_x, widths = size[0], size[1], size[2:]
        params.append(slice(at_p, at_p + n_p))
        state.append(slice(at_x, at_x + n_x))
        at_p, at_x = at_p + n_p, at_x + n_x
        spans = []
        for w in widths:
            spans.append(slice(at_b, at_b + w))
            at_b += w
        ports.append(spans)
        flows.append(at_f)
        at_f += len(widths)          # the inputs' flows, then the outputs' "written" flags
    last, at_l = [], 0
    for i, comp in enumerate(comps):
        spans = []
        for m, port in enumerate(inputs[i]):
            src = source_of.get(id(port))
            w = sizes[src[0]][2 + len(inputs[src[0]]) + src[1]] if src else sizes[i][2 + m]
            spans.append(slice(at_l, at_l + w))
            at_l += w
        last.append(spans)
    held, outs, at_o, at_w = [], [], 0, 0
    for i in range(len(comps)):
        spans = []
        for w in sizes[i][2 + len(inputs[i]):]:
            spans.append(slice(at_o, at_o + w))
            at_o += w
        held.append(spans)
        outs.append(at_w)
        at_w += len(outputs[i])
    return _Layout(comps, [s for _, s, _, _ in plan], inputs, outputs, channel_of, source_of,
                   {id(c): i for i, c in enumerate(comps)}, params, state, ports, last, held, flows,
                   outs, at_f, at_w, sizes, at_b, at_l, at_o)


def _span(name: str, s: slice) -> str:
    return f"{name}[{int(s.start)}:{int(s.stop)}]"


def _assign(pad: str, target: str, a: int, n: int, source: str | None = None, b: int = 0) -> list[str]:
    """``target[a:a+n] = source[b:b+n]`` (zeros when ``source`` is None), as an element
    assignment when n is 1: most ports carry one value, and the kernel's compile time
    grows with its loops."""
    if n <= 0:
        return []
    into = f"{target}[{a}]" if n == 1 else f"{target}[{a}:{a + n}]"
    value = "0.0" if source is None else f"{source}[{b}]" if n == 1 else f"{source}[{b}:{b + n}]"
    return [f"{pad}{into} = {value}"]


def _copy(pad: str, into: slice, source: slice | None, what: str) -> list[str]:
    """Lines filling B[into] from ``what``[source] (zeros where it is shorter, or when None)."""
    n = 0 if source is None else min(into.stop - into.start, source.stop - source.start)
    lines = _assign(pad, "B", into.start, n, what, source.start) if source is not None else []
    return lines + _assign(pad, "B", into.start + n, into.stop - into.start - n)


def _source(lay: _Layout) -> str:
    """The kernel's Python source: generated names and integers only."""
    lines = ["from numba import njit", "", "",
             "@njit(cache=True, nogil=True, boundscheck=True)",
             "def kernel(k0, ticks, new, seen, trig, wrote, P, X, F, B, L, O):",
             "    done = 0",
             "    while done < ticks:",
             "        k = k0 + done"]
    for i in range(len(lay.comps)):
        pad = "        "
        stride = int(lay.strides[i])
        if stride == 0:            # event-driven: when an event port received data
            lines.append(f"{pad}if trig[{i}]:")
            pad += "    "
        elif stride != 1:
            lines.append(f"{pad}if trig[{i}] or k % {stride} == 0:")
            pad += "    "
        lines.append(f"{pad}trig[{i}] = False")
        n_in = len(lay.inputs[i])
        for m, port in enumerate(lay.inputs[i]):
            f, keep, into = lay.flows[i] + m, lay.last[i][m], lay.ports[i][m]
            lines.append(f"{pad}# input {m} of component {i}")
            src = lay.source_of.get(id(port))
            if src is None:
                lines.append(f"{pad}F[{f}] = seen[{f}]")
            else:
                c = lay.channel_of[id(port.channels[0])]
                out = lay.held[src[0]][src[1]]
                lines += [f"{pad}if new[{c}]:",
                          f"{pad}    new[{c}] = False",
                          f"{pad}    seen[{f}] = True",
                          f"{pad}    F[{f}] = 2",
                          *_assign(pad + "    ", "L", keep.start, out.stop - out.start, "O", out.start),
                          f"{pad}else:",
                          f"{pad}    F[{f}] = seen[{f}]"]
            # the sample the step sees is fresh each time, as the interpreted hook's copy
            # (L holds zeros until the input first reads)
            lines += _copy(pad, into, keep, "L")
        n_out = len(lay.outputs[i])
        for j in range(n_out):      # outputs start as zeros, each to be written, as interpreted
            lines += _copy(pad, lay.ports[i][n_in + j], None, "B")
            lines.append(f"{pad}F[{lay.flows[i] + n_in + j}] = 1")
        f0 = lay.flows[i]
        args = [_span("P", lay.params[i]), _span("X", lay.state[i]), f"F[{f0}:{f0 + n_in + n_out}]"]
        args += [_span("B", s) for s in lay.ports[i]]
        lines.append(f"{pad}s = step{i}({', '.join(args)})")
        for j, port in enumerate(lay.outputs[i]):   # the step may leave an output unwritten
            into, scratch = lay.held[i][j], lay.ports[i][n_in + j]
            lines.append(f"{pad}if F[{f0 + n_in + j}] != 0:")
            lines += _assign(pad + "    ", "O", into.start, into.stop - into.start, "B", scratch.start)
            lines.append(f"{pad}    wrote[{lay.outs[i] + j}] = True")
            for ch in port.channels:
                lines.append(f"{pad}    new[{lay.channel_of[id(ch)]}] = True")
                if ch.input.event:
                    lines.append(f"{pad}    trig[{lay.index[id(ch.input.owner)]}] = True")
        lines += [f"{pad}if s != 0:", f"{pad}    return done, {i}, s"]
    lines += ["        done += 1", "    return done, -1, 0", ""]
    return "\n".join(lines)


@dataclass
class Chunk:
    """What a chunk did: the ticks it completed, and where it stopped inside the next
    one (the component whose step returned ``code``; None when it did not)."""

    done: int
    stopped: KernelComponent | None = None
    stopped_at: int = -1
    code: int = 0


class CompiledPlan:
    """One engine plan as a kernel, with the arrays it runs on."""

    def __init__(self, plan: Plan) -> None:
        self.layout = lay = _layout(plan)
        self.kernel = load(_source(lay), [step_of(type(c)) for c in lay.comps],
                           f"the schedule of {len(lay.comps)} components")

    def run(self, k0: int, ticks: int) -> Chunk | None:
        """Run up to ``ticks`` ticks from engine tick ``k0`` and write the results back;
        None (nothing run) when a size differs from the layout's (a list property or a
        port resized between chunks): the plan must be generated again."""
        lay = self.layout
        comps = lay.comps
        params = [c.pack_params() for c in comps]
        states = [c.pack_state() for c in comps]
        if any(_sizes(c, p, x) != size for c, p, x, size in zip(comps, params, states, lay.sizes)):
            return None
        new = np.array([ch.new for c in comps for p in c.kernel_outputs() for ch in p.channels],
                       dtype=np.bool_)
        seen = np.zeros(lay.n_flows, dtype=np.bool_)
        trig = np.array([c._triggered for c in comps], dtype=np.bool_)
        wrote = np.zeros(lay.n_outs, dtype=np.bool_)
        P = np.concatenate(params + [np.zeros(0)])
        X = np.concatenate(states + [np.zeros(0)])
        F = np.zeros(lay.n_flows, dtype=np.int64)
        B, L, O = np.zeros(lay.buffer), np.zeros(lay.lasts), np.zeros(lay.helds)
        for i in range(len(comps)):
            for m, port in enumerate(lay.inputs[i]):
                seen[lay.flows[i] + m] = port.last is not None
                if port.last is not None:
                    _fill(L[lay.last[i][m]], port.last)
            for j, port in enumerate(lay.outputs[i]):
                if port.last is not None:
                    _fill(O[lay.held[i][j]], port.last)
        done, stopped, code = self.kernel(k0, ticks, new, seen, trig, wrote, P, X, F, B, L, O)
        for i, comp in enumerate(comps):
            comp._triggered = bool(trig[i])
            comp.unpack_state(X[lay.state[i]])
            for m, port in enumerate(lay.inputs[i]):
                if seen[lay.flows[i] + m] and port.channels:
                    port.last = comp.output_sample(port, L[lay.last[i][m]])
                    width = lay.last[i][m].stop - lay.last[i][m].start
                    if port.type == "doubles" and width != comp.port_size(port):
                        conform(comp, port.name, np.zeros(width), comp.port_size(port))  # its report
            for j, port in enumerate(lay.outputs[i]):
                if wrote[lay.outs[i] + j]:
                    port.last = comp.output_sample(port, O[lay.held[i][j]])
                for ch in port.channels:
                    ch.value = port.last
                    ch.new = bool(new[lay.channel_of[id(ch)]])
        if stopped < 0:
            return Chunk(int(done))
        return Chunk(int(done), comps[stopped], int(stopped), int(code))


def handle_status(comp: KernelComponent, code: int) -> None:
    """The component's ``on_status`` for its code, under the rule of a failing update hook."""
    try:
        comp.on_status(code)
    except Exception as exc:   # the interpreted hook raises it: the same rule
        comp._update_failed(exc)


def _fill(arr: np.ndarray, sample: Any) -> None:
    values = np.atleast_1d(np.asarray(sample, dtype=float)).ravel()
    n = min(arr.size, values.size)
    arr[:n] = values[:n]
