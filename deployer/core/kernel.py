"""A component's per-tick maths written once, as a compilable ``step_kernel`` function.

A ``KernelComponent`` declares its maths as a plain function in numba's subset,

    @staticmethod
    def step_kernel(p, x, flow, in1, ..., out1, ...) -> int

where ``p`` holds the parameters and ``x`` the state (flat float64 arrays, in the order
the class's ``kernel = Kernel(params=..., state=...)`` names their attributes), ``flow``
the inputs' FlowStatus (NoData 0, OldData 1, NewData 2) followed by one flag per output
(1: written; a step that leaves an output unwritten this time sets it to 0), then one
float64 array per input port and one per output port, in declaration order, or all of
them as one tuple for a step declared ``step_kernel(p, x, flow, ports)`` (a
``double`` is an array of one; a ``bool`` or an ``int`` too, as 0.0/1.0 or the
integer's value). Each call gets zeros for its outputs and a fresh copy of its inputs'
last samples, conformed to the port's size by the library's rule (core/samples.py). It returns a status
code: 0 for a normal tick, anything else for the component's ``on_status`` to turn into
a message, a trip or the Exception state. (Not ``step``: that is TaskContext's one
cycle, which the engine calls.)

It runs in both modes. Compiled, the engine inlines it into one kernel for the graph,
or for each run of compiled components between Python ones (deployer/core/compiled.py,
segments.py), and packs and unpacks only between chunks of ticks. Elsewhere (a run
sampled by a tick hook that may read anything, or paced by the wall clock, a test
harness) this module's ``update_hook`` packs the ports and attributes into arrays and
calls it, compiled on its own by numba; with ``--no-jit`` it calls the Python function,
for a debugger. ``p`` is read-only: the interpreted update keeps it while the
attributes it is made of do not change. The shell (lifecycle, properties, operations,
messages) stays Python.
"""
from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .component import TaskContext
from .errors import LifecycleError
from .ports import InputPort, NoData, OutputPort
from .samples import conform

#: Port types a kernel carries, as float64 arrays (a bool as 0.0 or 1.0).
KERNEL_TYPES = ("double", "doubles", "bool", "int")


@dataclass(frozen=True)
class Kernel:
    """Which attributes make a KernelComponent's parameter and state arrays, in order.
    Each attribute is a float or a sequence of floats."""

    params: tuple[str, ...] = ()
    state: tuple[str, ...] = ()


def flatten(values: list[Any]) -> np.ndarray:
    """Floats and sequences of floats, end to end, as one float64 array."""
    try:        # floats only: one call (the interpreted mode packs every tick)
        return np.array(values, dtype=float).ravel()
    except (TypeError, ValueError):
        pass
    return np.concatenate([np.atleast_1d(np.asarray(v, dtype=float)).ravel() for v in values])


def unflatten(flat: np.ndarray, like: list[Any]) -> list[Any]:
    """``flat`` cut back into the shapes of ``like``: a float stays a float, a list a list
    of floats, an array an array."""
    out, at = [], 0
    for v in like:
        if isinstance(v, bool):
            out.append(bool(flat[at] != 0.0))
            at += 1
            continue
        if isinstance(v, (float, int)):
            out.append(flat.item(at))
            at += 1
            continue
        n = int(np.size(v))
        piece = flat[at:at + n]
        out.append(piece.tolist() if isinstance(v, (list, tuple)) else piece.reshape(np.shape(v)).copy())
        at += n
    return out


class KernelComponent(TaskContext):
    """A component whose update is its ``step_kernel`` (see the module's docstring)."""

    kernel: ClassVar[Kernel] = Kernel()
    #: (inputs, outputs) as of the last start: ports change only at configure, and the
    #: interpreted update runs every tick
    _kernel_ports: tuple[list[InputPort], list[OutputPort]] = ([], [])
    _kernel_tuple = False
    _kernel_fn: Callable[..., int] | None = None
    _kernel_sizes: list[int | None] = []
    _kernel_params: tuple[list[tuple[Any, Any]], np.ndarray] | None = None

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        if "step" in vars(cls):
            raise TypeError(f"{cls.__name__}.step: a KernelComponent's maths is its step_kernel; "
                            "step is TaskContext's cycle, which the engine calls")

    @staticmethod
    def step_kernel(p: np.ndarray, x: np.ndarray, flow: np.ndarray, *ports: np.ndarray) -> int:
        """The per-tick maths (override; numba subset)."""
        raise NotImplementedError

    def on_status(self, code: int) -> None:
        """Turn a nonzero status code of ``step_kernel`` into its rule (override). By
        default the component enters the Exception state."""
        raise LifecycleError(f"{self.name}: step_kernel returned status {code}")

    # -- the layout, shared with the compiled graph ---------------------------------------
    def kernel_inputs(self) -> list[InputPort]:
        """The input ports the step takes, in declaration order."""
        return [p for p in self.all_ports() if isinstance(p, InputPort)]

    def kernel_outputs(self) -> list[OutputPort]:
        """The output ports the step writes, in declaration order."""
        return [p for p in self.all_ports() if isinstance(p, OutputPort)]

    def port_size(self, port: InputPort | OutputPort) -> int:
        """The number of floats ``port`` carries (1 for a double, a bool or an int, and for
        an output of a message type that the component's ``output_sample`` makes from
        one float; such a port keeps the component in Python)."""
        if port.type != "doubles":
            return 1
        size = port.size
        if size is None:
            last = port.last
            size = int(np.size(last)) if last is not None else None
        if size is None:
            raise LifecycleError(f"{port.full_name}: the step needs its size, which is not known "
                                 "(declare it with size=...)")
        return int(size)

    def pack_params(self) -> np.ndarray:
        """The parameter array from the attributes."""
        names = self.kernel.params
        return flatten([getattr(self, a) for a in names]) if names else np.zeros(0)

    def pack_state(self) -> np.ndarray:
        """The state array from the attributes."""
        names = self.kernel.state
        return flatten([getattr(self, a) for a in names]) if names else np.zeros(0)

    def unpack_state(self, x: np.ndarray) -> None:
        """Write the state array back into the attributes, in their own shapes."""
        names = self.kernel.state
        if not names:
            return
        for name, value in zip(names, unflatten(x, [getattr(self, a) for a in names])):
            setattr(self, name, value)

    def sample_floats(self, port: InputPort | OutputPort, sample: Any) -> Any:
        """The floats of one of the port's samples: what ``output_sample`` made them from
        (override with it, for a port of a message type)."""
        return sample

    def output_sample(self, port: InputPort | OutputPort, value: np.ndarray) -> Any:
        """The port's sample for the step's array: a float for a double, a bool, an int
        (truncated; 0 for a value that is not finite, which no int holds), a copy for
        doubles. It never raises: the compiled mode writes a chunk back whole."""
        kind = port.type
        if kind == "double":
            return float(value[0])
        if kind == "bool":
            return bool(value[0] != 0.0)
        if kind == "int":
            v = float(value[0])
            return int(v) if math.isfinite(v) else 0
        return value.copy()

    # -- the interpreted mode ---------------------------------------------------------------
    def _start_checked(self) -> bool | None:
        self._kernel_ports = (self.kernel_inputs(), self.kernel_outputs())
        fn = step_of(type(self))
        self._kernel_tuple = takes_tuple(fn)
        # outside a graph kernel (a recorded or paced run, a test harness) the step runs
        # compiled on its own; --no-jit keeps it Python, for a debugger
        wanted = self.engine.jit if self.engine is not None else _jit_wanted()
        self._kernel_fn = (compiled_step(fn) if wanted and fn is not None else None) or self.step_kernel
        # sizes declared by a property are fixed from configure on; the others follow the data
        self._kernel_sizes = [p.size if p.type == "doubles" else 1
                              for p in self._kernel_ports[0] + self._kernel_ports[1]]
        self._kernel_params = None
        return super()._start_checked()

    def _params_now(self) -> np.ndarray:
        """pack_params, made again only when an attribute changed (every tick runs it)."""
        names = self.kernel.params
        values = [getattr(self, a) for a in names]
        held = self._kernel_params
        if held is not None and all(map(_unchanged, values, held[0])):
            return held[1]
        packed = flatten(values) if names else np.zeros(0)
        self._kernel_params = ([_frozen(v) for v in values], packed)
        return packed

    def _state_now(self) -> tuple[np.ndarray, bool]:
        """The state array, and whether it is the attribute itself (a single float array,
        which the step then updates in place: nothing to unpack)."""
        names = self.kernel.state
        if len(names) == 1:
            value = getattr(self, names[0])
            if type(value) is np.ndarray and value.dtype == np.float64 and value.ndim == 1 \
                    and value.flags.c_contiguous and value.flags.writeable:
                return value, True
        return self.pack_state(), False

    def update_hook(self) -> None:
        """Run ``step_kernel`` once on arrays made from the ports and attributes."""
        inputs, outputs = self._kernel_ports
        sizes = self._kernel_sizes
        n_in = len(inputs)
        flow = np.ones(n_in + len(outputs), dtype=np.int64)    # outputs: written, unless unset
        arrays = []
        for i, port in enumerate(inputs):
            status, sample = port.read()
            flow[i] = int(status)
            n = sizes[i] or self.port_size(port)
            if status == NoData:
                arr = np.zeros(n)
            elif port.type == "doubles":    # the library's size rule, and its report
                arr = np.array(conform(self, port.name, sample, n), dtype=float)
            else:
                arr = np.array([float(sample)])
            arrays.append(arr)
        outs = [np.zeros(sizes[n_in + j] or self.port_size(p)) for j, p in enumerate(outputs)]
        x, in_place = self._state_now()
        args = (self._params_now(), x, flow, *(((*arrays, *outs),) if self._kernel_tuple else (*arrays, *outs)))
        try:
            code = int(self._kernel_fn(*args))
        except Exception as exc:
            if self._kernel_fn is self.step_kernel or not refused(exc):
                raise
            # numba cannot type it (nothing ran): Python from now on, as interpreted
            self._kernel_fn = self.step_kernel
            code = int(self.step_kernel(*args))
        if not in_place:
            self.unpack_state(x)
        for j, (port, arr) in enumerate(zip(outputs, outs)):
            if flow[n_in + j]:
                port.write(self.output_sample(port, arr))
        if code:
            self.on_status(code)


_NEVER_SAME = object()


def _frozen(value: Any) -> tuple[Any, Any]:
    """``value`` and a copy of its contents, for _unchanged (a list of anything but
    numbers is never taken as unchanged: its entries may change in place)."""
    if isinstance(value, np.ndarray):
        return value, value.tobytes()
    if isinstance(value, list):
        flat = all(type(v) in (float, int, bool) for v in value)
        return value, tuple(value) if flat else _NEVER_SAME
    return value, value


def _unchanged(value: Any, frozen: tuple[Any, Any]) -> bool:
    """Whether ``value`` is the object frozen, with the same contents (a list or an array
    may have been changed in place)."""
    if value is not frozen[0]:
        return False
    if isinstance(value, np.ndarray):
        return value.tobytes() == frozen[1]
    if isinstance(value, list):
        return frozen[1] is not _NEVER_SAME and tuple(value) == frozen[1]
    return True


_compiled: dict[int, tuple[Callable[..., int], Any]] = {}


def compiled_step(fn: Callable[..., int]) -> Any:
    """``fn`` compiled on its own by numba (cached on disk where its source allows), or
    None without numba. It is typed at its first call, which raises a numba error when it
    cannot be (``refused``)."""
    entry = _compiled.get(id(fn))
    if entry is None or entry[0] is not fn:
        try:
            from numba import njit
        except ImportError:
            return None
        cacheable = inspect.getsourcefile(fn) is not None and not fn.__code__.co_filename.startswith("<")
        dispatcher = njit(cache=cacheable, boundscheck=True, nogil=True)(fn)
        if cacheable:
            _keyed_cache(dispatcher, fn)
        entry = _compiled[id(fn)] = (fn, dispatcher)
    return entry[1]


def _keyed_cache(dispatcher: Any, fn: Callable[..., int]) -> None:
    """Key numba's cached machine code of ``fn`` on everything it is compiled from.

    numba checks only the file ``fn`` is written in: a helper it calls from another
    module (``register_jitable``), edited, would leave the old code in use. Its index
    key gets kernel_cache.step_key, which follows the helpers, so every version of them
    is an entry of its own (wherever numba keeps its cache, and for every process)."""
    from .kernel_cache import step_key
    cache = getattr(dispatcher, "_cache", None)
    index_key = getattr(cache, "_index_key", None)
    if index_key is None:       # a numba without this hook: its own check only
        return
    key = step_key(fn)
    cache._index_key = lambda sig, codegen: (*index_key(sig, codegen), key)


def refused(exc: Exception) -> bool:
    """Whether ``exc`` is numba refusing to compile a step (not the step failing)."""
    try:
        from numba.core.errors import NumbaError
    except ImportError:
        return False
    return isinstance(exc, NumbaError)


def _jit_wanted() -> bool:
    from .compiled import jit_wanted    # compiled imports this module
    return jit_wanted()


def takes_tuple(fn: Callable[..., int] | None) -> bool:
    """Whether a step takes its port arrays as one tuple, ``step_kernel(p, x, flow, ports)``:
    the form for a component whose ports are made at configure, in any number (numba
    inlines no ``*ports``)."""
    if fn is None:
        return False
    names = inspect.signature(fn).parameters
    return list(names)[3:] == ["ports"] and len(names) == 4


def step_of(cls: type) -> Callable[..., int] | None:
    """The plain function behind a KernelComponent class's step, or None for any other."""
    if not (isinstance(cls, type) and issubclass(cls, KernelComponent)):
        return None
    fn = None
    for klass in cls.__mro__:
        if "step_kernel" in klass.__dict__:
            fn = klass.__dict__["step_kernel"]
            break
    fn = getattr(fn, "__func__", fn)
    return None if fn is getattr(KernelComponent.step_kernel, "__func__", None) else fn
