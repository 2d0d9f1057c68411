"""The whole schedule as one numba kernel that runs many ticks per call.

When every component of a plan is a KernelComponent (deployer/core/kernel.py) with a
period, the engine generates one function: per tick, in data-flow order, each step
function inlined, each connection a float64 array, each port's FlowStatus an integer,
exactly as ``Engine._run_plan`` would do it with the components' interpreted
``update_hook``. Python packs the components' attributes and ports into arrays before
a chunk of ticks and unpacks them after, so between chunks everything (properties,
operations, ``--at`` statements, the console) sees and changes the same values as in the
interpreted mode. A chunk ends at the next scheduled statement, at the end of the run, or
after a tick in which a step returned a status code, which its component's ``on_status``
then handles. Indexing is bounds-checked: a step that fails, or does not compile, leaves
the Python side as it was before the chunk, and the schedule goes on interpreted, where
the failing component's update fails by the usual rule.

Event ports trigger their components within the tick, as in the interpreted schedule.
What does not compile yet runs interpreted, whole: a component without a step, a slave, a
buffer connection, a port that a recorder or topic taps, a wake-up (``wake_after``), the
wall clock.
``Engine.jit_refusal`` says why.

The generated source holds only generated names and integers, never script text. It is
written to the user's cache folder under a hash of the step functions' code and of the
graph's shape, and numba caches its machine code beside it: a second run of the same graph
loads it instead of compiling.
"""
from __future__ import annotations

import functools
import hashlib
import importlib.util
import inspect
import logging
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .component import NEVER
from .errors import LifecycleError
from .kernel import KERNEL_TYPES, KernelComponent, step_of
from .lifecycle import State
from .ports import InputPort, OutputPort

log = logging.getLogger("deployer")

#: Environment variable that turns the compiled mode off, as ``--no-jit`` does.
NO_JIT_ENV = "DEPLOYER_NO_JIT"
#: Environment variable naming the folder of the generated kernels.
CACHE_ENV = "DEPLOYER_CACHE"


def jit_wanted() -> bool:
    """False when the environment asks for the interpreted mode."""
    return os.environ.get(NO_JIT_ENV, "").strip().lower() in ("", "0", "false", "no")


def cache_folder() -> Path:
    """Where generated kernels and numba's cache of them live: a user folder, since the
    installed package may be read-only."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "deployer" / "kernels"


def numba_available() -> bool:
    """True when numba can be imported."""
    return importlib.util.find_spec("numba") is not None


def live_refusal(plan: list[tuple[Any, int, list[Any], bool]]) -> str:
    """Why the components' states or taps keep this plan from running as one kernel now
    ("" if nothing does): a recorder or a topic may tap a port at any time."""
    for comp, _, _, _ in plan:
        if comp.state is not State.Running:
            return f"{comp.name} is {comp.state.name}, not Running"
        if comp._wake_tick != NEVER:
            return f"{comp.name} asked for a wake-up"
        for port in comp.kernel_outputs():
            if port.sinks:
                return f"{port.full_name} is recorded or published"
    return ""


def refusal(plan: list[tuple[Any, int, list[Any], bool]]) -> str:
    """Why the shape of this plan keeps it from running as one kernel ("" if nothing does):
    it holds until the schedule changes."""
    members = {id(c) for c, _, _, _ in plan}
    for comp, stride, slaves, _ in plan:
        if not isinstance(comp, KernelComponent) or step_of(type(comp)) is None:
            return f"{comp.name} ({comp.type_name}) has no compilable step"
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
    """Where each component's parameters, state, flows and port arrays lie in the kernel's
    flat arrays P, X, F and B (slices baked into the generated code)."""

    comps: list[KernelComponent]
    strides: list[int]
    inputs: list[list[InputPort]]
    outputs: list[list[OutputPort]]
    channel_of: dict[int, int]          # id(Channel) -> index into ``new``
    source_of: dict[int, tuple[int, int]]   # id(InputPort) -> (component, output) feeding it
    sizes: list[tuple[int, ...]]        # per component: input sizes then output sizes
    params: list[slice]
    state: list[slice]
    ports: list[list[slice]]            # per component: into B, inputs then outputs
    flows: list[int]                    # per component: its first entry in F (and in seen)
    index: dict[int, int]               # id(component) -> its place in the plan


def _layout(plan: list[tuple[Any, int, list[Any], bool]]) -> _Layout:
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
    sizes = [tuple(c.port_size(p) for p in ins + outs) for c, ins, outs in zip(comps, inputs, outputs)]
    params, state, ports, flows = [], [], [], []
    at_p = at_x = at_b = at_f = 0
    for comp, size in zip(comps, sizes):
        n_p, n_x = comp.pack_params().size, comp.pack_state().size
        params.append(slice(at_p, at_p + n_p))
        state.append(slice(at_x, at_x + n_x))
        at_p, at_x = at_p + n_p, at_x + n_x
        ports.append([slice(at_b + sum(size[:k]), at_b + sum(size[:k + 1])) for k in range(len(size))])
        at_b += sum(size)
        flows.append(at_f)
        at_f += len(comp.kernel_inputs())
    return _Layout(comps, [s for _, s, _, _ in plan], inputs, outputs, channel_of, source_of, sizes,
                   params, state, ports, flows, {id(c): i for i, c in enumerate(comps)})


def _span(name: str, s: slice) -> str:
    return f"{name}[{int(s.start)}:{int(s.stop)}]"


def _source(lay: _Layout) -> str:
    """The kernel's Python source: generated names and integers only."""
    lines = ["from numba import njit", "", "",
             "@njit(cache=True, nogil=True, boundscheck=True)",
             "def kernel(k0, ticks, new, seen, status, ran, trig, P, X, F, B):",
             "    done = 0",
             "    while done < ticks:",
             "        k = k0 + done",
             "        stop = False"]
    for i, comp in enumerate(lay.comps):
        pad = "        "
        stride = int(lay.strides[i])
        if stride == 0:            # event-driven: when an event port received data
            lines.append(f"{pad}if trig[{i}]:")
            pad += "    "
        elif stride != 1:
            lines.append(f"{pad}if trig[{i}] or k % {stride} == 0:")
            pad += "    "
        lines.append(f"{pad}trig[{i}] = False")
        for m, port in enumerate(lay.inputs[i]):
            src = lay.source_of.get(id(port))
            f = lay.flows[i] + m
            lines.append(f"{pad}# input {m} of component {i}")
            if src is None:
                lines.append(f"{pad}F[{f}] = 1 if seen[{f}] else 0")
                continue
            c = lay.channel_of[id(port.channels[0])]
            a, b = src
            into = lay.ports[i][m]
            source = lay.ports[a][len(lay.inputs[a]) + b]
            n = min(into.stop - into.start, source.stop - source.start)
            lines += [f"{pad}if new[{c}]:",
                      f"{pad}    new[{c}] = False",
                      f"{pad}    seen[{f}] = True",
                      f"{pad}    F[{f}] = 2",
                      f"{pad}    for e in range({n}):",
                      f"{pad}        B[{into.start} + e] = B[{source.start} + e]",
                      f"{pad}    for e in range({into.start + n}, {into.stop}):",
                      f"{pad}        B[e] = 0.0",
                      f"{pad}else:",
                      f"{pad}    F[{f}] = 1 if seen[{f}] else 0"]
        args = [_span("P", lay.params[i]), _span("X", lay.state[i]),
                f"F[{lay.flows[i]}:{lay.flows[i] + len(lay.inputs[i])}]"]
        args += [_span("B", s) for s in lay.ports[i]]
        lines.append(f"{pad}s = step{i}({', '.join(args)})")
        lines.append(f"{pad}ran[{i}] = True")
        for port in lay.outputs[i]:
            for ch in port.channels:
                lines.append(f"{pad}new[{lay.channel_of[id(ch)]}] = True")
                if ch.input.event:
                    lines.append(f"{pad}trig[{lay.index[id(ch.input.owner)]}] = True")
        lines += [f"{pad}if s != 0:", f"{pad}    status[{i}] = s", f"{pad}    stop = True"]
    lines += ["        done += 1", "        if stop:", "            break", "    return done", ""]
    return "\n".join(lines)


@functools.lru_cache(maxsize=None)
def _code_of(fn: Callable[..., int]) -> bytes:
    """What identifies a step's code: its source, or its bytecode when there is none."""
    try:
        return inspect.getsource(fn).encode()
    except (OSError, TypeError):
        return fn.__code__.co_code + repr(fn.__code__.co_consts).encode()


def _fingerprint(lay: _Layout, source: str) -> str:
    h = hashlib.sha256(source.encode())
    for comp in lay.comps:
        fn = step_of(type(comp))
        h.update(_code_of(fn) + repr((fn.__module__, fn.__qualname__)).encode())
    return h.hexdigest()[:24]


_kernels: dict[str, Callable[..., int]] = {}


def _compile(lay: _Layout) -> Callable[..., int]:
    """The kernel of this layout, loaded from the cache folder or generated there."""
    from numba import njit
    source = _source(lay)
    key = _fingerprint(lay, source)
    if key in _kernels:
        return _kernels[key]
    folder = cache_folder()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"graph_{key}.py"
    if not path.exists() or path.read_text() != source:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(source)
        tmp.replace(path)       # atomic: another process may be loading the same kernel
    name = f"deployer_graph_{key}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    for i, comp in enumerate(lay.comps):
        # the steps are globals of the kernel: numba inlines them into its machine code,
        # and the file's name already changes with their code
        setattr(module, f"step{i}", njit(inline="always", boundscheck=True)(step_of(type(comp))))
    sys.modules[name] = module
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    _kernels[key] = module.kernel
    return module.kernel


class CompiledPlan:
    """One engine plan as a kernel, with the arrays it runs on."""

    def __init__(self, plan: list[tuple[Any, int, list[Any], bool]]) -> None:
        self.layout = lay = _layout(plan)
        self.kernel = _compile(lay)

    def run(self, k0: int, ticks: int) -> tuple[int, list[tuple[KernelComponent, int]]]:
        """Run up to ``ticks`` ticks from engine tick ``k0``; return how many ran and the
        status codes of the last one's steps (fewer ticks ran when there are any)."""
        lay = self.layout
        comps = lay.comps
        new = np.zeros(len(lay.channel_of), dtype=np.bool_)
        seen = np.zeros(sum(len(ins) for ins in lay.inputs), dtype=np.bool_)
        status = np.zeros(len(comps), dtype=np.int64)
        ran = np.zeros(len(comps), dtype=np.bool_)
        trig = np.array([c._triggered for c in comps], dtype=np.bool_)
        P = np.concatenate([c.pack_params() for c in comps] or [np.zeros(0)])
        X = np.concatenate([c.pack_state() for c in comps] or [np.zeros(0)])
        B = np.zeros(lay.ports[-1][-1].stop if comps and lay.ports[-1] else 0)
        F = np.zeros(seen.size, dtype=np.int64)
        for i in range(len(comps)):
            n_in = len(lay.inputs[i])
            for m, port in enumerate(lay.inputs[i]):
                seen[lay.flows[i] + m] = port.last is not None
                if port.last is not None:
                    _fill(B[lay.ports[i][m]], port.last)
                for ch in port.channels:
                    new[lay.channel_of[id(ch)]] = ch.new
            for j, port in enumerate(lay.outputs[i]):
                if port.last is not None:
                    _fill(B[lay.ports[i][n_in + j]], port.last)
        done = int(self.kernel(k0, ticks, new, seen, status, ran, trig, P, X, F, B))
        for i, comp in enumerate(comps):
            comp._triggered = bool(trig[i])
            comp.unpack_state(X[lay.state[i]])
            n_in = len(lay.inputs[i])
            for m, port in enumerate(lay.inputs[i]):
                if seen[lay.flows[i] + m]:
                    port.last = comp.output_sample(port, B[lay.ports[i][m]])  # type: ignore[arg-type]
            for j, port in enumerate(lay.outputs[i]):
                if ran[i]:
                    port.last = comp.output_sample(port, B[lay.ports[i][n_in + j]])
                for ch in port.channels:
                    ch.value = port.last
                    ch.new = bool(new[lay.channel_of[id(ch)]])
        return done, [(comp, int(status[i])) for i, comp in enumerate(comps) if status[i]]


def handle_status(codes: list[tuple[KernelComponent, int]]) -> None:
    """Each component's ``on_status`` for its code, under the rule of a failing update hook."""
    for comp, code in codes:
        try:
            comp.on_status(code)
        except Exception as exc:   # the interpreted hook raises it: the same rule
            comp._update_failed(exc)


def _fill(arr: np.ndarray, sample: Any) -> None:
    values = np.atleast_1d(np.asarray(sample, dtype=float)).ravel()
    n = min(arr.size, values.size)
    arr[:n] = values[:n]
