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

A plan with components that do not compile (without a step, or with an update hook of
their own, slaves, a buffer connection), a port that a recorder or topic taps, or a
pending ``wake_after``, or a tick hook that says what it reads (a Session's recorder)
runs split: the runs of compiled components between them are kernels of their own,
called tick by tick (deployer/core/segments.py). The wall clock, a profile, a tick hook
that may read anything or a console call keep the whole schedule interpreted.
``Engine.jit_refusal`` says why.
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
from .kernel import KERNEL_TYPES, KernelComponent, step_of, takes_tuple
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


def component_refusal(comp: TaskContext, slaves: list[Any]) -> str:
    """Why this component cannot run inside a kernel ("" if it can): it holds until the
    schedule changes. Its ports may connect to components outside the kernel."""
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
        if any(ch.queue is not None for ch in port.channels):
            return f"{port.full_name} has a buffer connection"
    converts = kind.output_sample is not KernelComponent.output_sample
    for port in comp.kernel_outputs():
        # another type only where the component makes its samples from floats, and only
        # for readers outside the kernel (theirs are not floats)
        if port.type not in KERNEL_TYPES and not converts:
            return f"{port.full_name} carries {port.type}"
        if any(ch.queue is not None for ch in port.channels):
            return f"{port.full_name} feeds a buffer"
    return ""


def refusal(plan: Plan) -> str:
    """Why the shape of this plan keeps it from running as one kernel ("" if nothing does):
    it holds until the schedule changes."""
    members = {id(c) for c, _, _, _ in plan}
    for comp, _, slaves, _ in plan:
        why = component_refusal(comp, slaves)
        if why:
            return why
        for port in comp.kernel_inputs():
            if any(id(ch.output.owner) not in members for ch in port.channels):
                return f"{port.full_name} is fed from outside the schedule"
        for port in comp.kernel_outputs():
            if any(id(ch.input.owner) not in members for ch in port.channels):
                return f"{port.full_name} feeds a component outside the schedule"
    if not numba_available():
        return "numba is not installed"
    return ""


@dataclass
class _Layout:
    """Where everything lies in the kernel's flat arrays (slices baked into the code): the
    parameters P, the state X, the flows F (and ``seen``), the samples the steps see B,
    and each input's last sample L, kept at its writer's width as ``port.last`` is; O the
    outputs' last samples, then those of the writers outside the kernel that feed it."""

    comps: list[KernelComponent]
    strides: list[int]
    inputs: list[list[InputPort]]
    outputs: list[list[OutputPort]]
    channels: list[Any]                     # the kernel's channels, in the order of ``new``
    channel_of: dict[int, int]              # id(Channel) -> index into ``new``
    feed: dict[int, tuple[int, slice]]      # id(InputPort) -> (its channel, the writer's sample in O)
    external: list[tuple[Any, int, slice]]  # channels from outside: (channel, index, sample in O)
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


def sample_width(value: Any) -> int:
    """How many floats a sample of a kernel's port type holds (a number: one)."""
    kind = type(value)
    if kind is np.ndarray:
        return int(value.size)
    return 1 if kind in (float, int, bool) else len(value)


def _outside_width(port: InputPort, reader: KernelComponent) -> int:
    """The width of the samples a writer outside the kernel sends ``port``: its last one's,
    else its declared size, else the reader's."""
    ch = port.channels[0]
    if ch.value is not None:
        return sample_width(ch.value)
    writer = ch.output
    if writer.type == "doubles" and writer.size is not None:
        return int(writer.size)
    return reader.port_size(port)


def _layout(plan: Plan) -> _Layout:
    comps = [c for c, _, _, _ in plan]
    index = {id(c): i for i, c in enumerate(comps)}
    inputs = [c.kernel_inputs() for c in comps]
    outputs = [c.kernel_outputs() for c in comps]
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
    held, outs, at_o, at_w = [], [], 0, 0
    for i in range(len(comps)):
        spans = []
        for w in sizes[i][2 + len(inputs[i]):]:
            spans.append(slice(at_o, at_o + w))
            at_o += w
        held.append(spans)
        outs.append(at_w)
        at_w += len(outputs[i])
    channels: list[Any] = []
    feed: dict[int, tuple[int, slice]] = {}
    external: list[tuple[Any, int, slice]] = []
    for i, outs_i in enumerate(outputs):
        for j, port in enumerate(outs_i):
            for ch in port.channels:
                if id(ch.input.owner) in index:
                    feed[id(ch.input)] = (len(channels), held[i][j])
                    channels.append(ch)
    for i, comp in enumerate(comps):
        for port in inputs[i]:
            if port.channels and id(port) not in feed:      # a writer outside the kernel
                w = _outside_width(port, comp)
                span = slice(at_o, at_o + w)
                at_o += w
                feed[id(port)] = (len(channels), span)
                external.append((port.channels[0], len(channels), span))
                channels.append(port.channels[0])
    last, at_l = [], 0
    for i, comp in enumerate(comps):
        spans = []
        for m, port in enumerate(inputs[i]):
            fed = feed.get(id(port))
            w = fed[1].stop - fed[1].start if fed else sizes[i][2 + m]
            spans.append(slice(at_l, at_l + w))
            at_l += w
        last.append(spans)
    return _Layout(comps, [s for _, s, _, _ in plan], inputs, outputs, channels,
                   {id(ch): c for c, ch in enumerate(channels)}, feed, external, index, params,
                   state, ports, last, held, flows, outs, at_f, at_w, sizes, at_b, at_l, at_o)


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
            fed = lay.feed.get(id(port))
            if fed is None:
                lines.append(f"{pad}F[{f}] = seen[{f}]")
            else:
                c, out = fed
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
        spans = [_span("B", s) for s in lay.ports[i]]
        if takes_tuple(step_of(type(lay.comps[i]))):
            args.append(f"({', '.join(spans)}{',' if len(spans) == 1 else ''})")
        else:
            args += spans
        lines.append(f"{pad}s = step{i}({', '.join(args)})")
        for j, port in enumerate(lay.outputs[i]):   # the step may leave an output unwritten
            into, scratch = lay.held[i][j], lay.ports[i][n_in + j]
            lines.append(f"{pad}if F[{f0 + n_in + j}] != 0:")
            lines += _assign(pad + "    ", "O", into.start, into.stop - into.start, "B", scratch.start)
            lines.append(f"{pad}    wrote[{lay.outs[i] + j}] = True")
            for ch in port.channels:      # a reader outside: Python delivers it (Segment)
                reader = lay.index.get(id(ch.input.owner))
                if reader is None:
                    continue
                lines.append(f"{pad}    new[{lay.channel_of[id(ch)]}] = True")
                if ch.input.event:
                    lines.append(f"{pad}    trig[{reader}] = True")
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
    """One engine plan (or a run of it) as a kernel, with the arrays it runs on.

    ``pack`` fills the arrays from the components, ports and channels, ``call`` runs the
    kernel on them, ``unpack`` writes them back. Between ``pack`` and ``unpack`` the
    arrays hold the components' state, and the channels among them are the kernel's; a
    channel from a writer outside is handed over at ``pack`` (its NewData flag then lives
    in ``new``) and handed back at ``unpack``."""

    def __init__(self, plan: Plan) -> None:
        self.layout = lay = _layout(plan)
        self.kernel = load(_source(lay), [step_of(type(c)) for c in lay.comps],
                           f"the schedule of {len(lay.comps)} components")
        # X, L and O are views of one array, new, seen and trig of another: a snapshot of
        # the kernel's state is two copies (Segment)
        n_x = sum(s.stop - s.start for s in lay.state)
        self.floats = np.zeros(n_x + lay.lasts + lay.helds)
        self.X = self.floats[:n_x]
        self.L = self.floats[n_x:n_x + lay.lasts]
        self.O = self.floats[n_x + lay.lasts:]
        n_c, n = len(lay.channels), len(lay.comps)
        self.flags = np.zeros(n_c + lay.n_flows + n, dtype=np.bool_)
        self.new = self.flags[:n_c]
        self.seen = self.flags[n_c:n_c + lay.n_flows]
        self.trig = self.flags[n_c + lay.n_flows:]
        self.wrote = np.zeros(lay.n_outs, dtype=np.bool_)
        self.P = np.zeros(0)
        self.F = np.zeros(lay.n_flows, dtype=np.int64)
        self.B = np.zeros(lay.buffer)

    def run(self, k0: int, ticks: int) -> Chunk | None:
        """Run up to ``ticks`` ticks from engine tick ``k0`` and write the results back;
        None (nothing run) when a size differs from the layout's (a list property or a
        port resized between chunks): the plan must be generated again."""
        if not self.pack():
            return None
        done, stopped, code = self.call(k0, ticks)
        self.unpack()
        if stopped < 0:
            return Chunk(int(done))
        return Chunk(int(done), self.layout.comps[stopped], int(stopped), int(code))

    def pack(self) -> bool:
        """Fill the arrays; False (nothing changed) when a size differs from the layout's."""
        lay = self.layout
        comps = lay.comps
        params = [c.pack_params() for c in comps]
        states = [c.pack_state() for c in comps]
        if any(_sizes(c, p, x) != size for c, p, x, size in zip(comps, params, states, lay.sizes)):
            return False
        for ch, _, span in lay.external:
            if ch.value is not None and sample_width(ch.value) != span.stop - span.start:
                return False
        self.P = np.concatenate(params + [np.zeros(0)])
        self.X[:] = np.concatenate(states + [np.zeros(0)])
        self.floats[self.X.size:] = 0.0
        self.new[:] = [ch.new for ch in lay.channels]
        self.seen[:] = False
        self.wrote[:] = False
        L, O = self.L, self.O
        for i, comp in enumerate(comps):
            self.trig[i] = comp._triggered
            comp._triggered = False            # the kernel's now; Python's is a mailbox
            for m, port in enumerate(lay.inputs[i]):
                self.seen[lay.flows[i] + m] = port.last is not None
                if port.last is not None:
                    _fill(L[lay.last[i][m]], port.last)
            for j, port in enumerate(lay.outputs[i]):
                if port.last is not None:
                    _fill(O[lay.held[i][j]], comp.sample_floats(port, port.last))
        for ch, _, span in lay.external:
            if ch.value is not None:
                _fill(O[span], ch.value)
            ch.new = False                     # handed over: the kernel's reader consumes it
        return True

    def call(self, k0: int, ticks: int) -> tuple[int, int, int]:
        """The kernel on the arrays: (ticks done, the component that stopped it or -1, code)."""
        return self.kernel(k0, ticks, self.new, self.seen, self.trig, self.wrote, self.P, self.X,
                           self.F, self.B, self.L, self.O)

    def unpack(self) -> None:
        """Write the arrays back into the components, ports and channels."""
        lay = self.layout
        new, seen, L, O = self.new, self.seen, self.L, self.O
        for i, comp in enumerate(lay.comps):
            comp._triggered = bool(self.trig[i]) or comp._triggered
            comp.unpack_state(self.X[lay.state[i]])
            for m, port in enumerate(lay.inputs[i]):
                if seen[lay.flows[i] + m] and port.channels:
                    port.last = comp.output_sample(port, L[lay.last[i][m]])
                    width = lay.last[i][m].stop - lay.last[i][m].start
                    if port.type == "doubles" and width != comp.port_size(port):
                        conform(comp, port.name, np.zeros(width), comp.port_size(port))  # its report
            for j, port in enumerate(lay.outputs[i]):
                if self.wrote[lay.outs[i] + j]:
                    port.last = comp.output_sample(port, O[lay.held[i][j]])
        inside = len(lay.channels) - len(lay.external)     # the external ones come last
        for c, ch in enumerate(lay.channels):
            if c < inside:
                ch.new = bool(new[c])
                ch.value = ch.output.last
            else:       # handed back; its writer may have written again since the hand-over
                ch.new = bool(new[c]) or ch.new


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
