"""Ports, connection policies and the channels between them (RTT data-flow semantics)."""
from __future__ import annotations

import logging
from collections import deque
from dataclasses import dataclass, field, replace
from enum import IntEnum
from typing import TYPE_CHECKING, Any

from .errors import ConnectionError_, PropertyTypeError
from .samples import RULE_LONG, RULE_SHORT
from .types import lookup_type, register_type

if TYPE_CHECKING:
    from .component import TaskContext

log = logging.getLogger("deployer")


class FlowStatus(IntEnum):
    """What ``InputPort.read`` found: nothing yet, the last value again, or a new value."""
    NoData = 0
    OldData = 1
    NewData = 2


NoData, OldData, NewData = FlowStatus.NoData, FlowStatus.OldData, FlowStatus.NewData


@dataclass
class ConnPolicy:
    """RTT's connection policy: DATA keeps the latest sample, BUFFER a FIFO that drops the
    newest when full, CIRCULAR_BUFFER a FIFO that drops the oldest."""
    DATA = 0
    BUFFER = 1
    CIRCULAR_BUFFER = 2
    UNSYNC = 0
    LOCKED = 1
    LOCK_FREE = 2

    type: int = 0
    size: int = 0
    init: bool = False
    lock_policy: int = 2
    pull: bool = False
    transport: int = 0
    data_size: int = 0
    name_id: str = ""

    @property
    def is_buffer(self) -> bool:
        """True for BUFFER and CIRCULAR_BUFFER: such a connection delays by a tick in loops."""
        return self.type in (self.BUFFER, self.CIRCULAR_BUFFER)


class Channel:
    """One connection from an output port to an input port."""
    __slots__ = ("policy", "output", "input", "value", "new", "queue")

    def __init__(self, output: "OutputPort", input_: "InputPort", policy: ConnPolicy) -> None:
        self.policy = policy
        self.output = output
        self.input = input_
        self.value: Any = None
        self.new = False
        self.queue: deque | None = None
        if policy.is_buffer:
            size = max(int(policy.size), 1)
            self.queue = deque(maxlen=size if policy.type == ConnPolicy.CIRCULAR_BUFFER else None)

    def push(self, sample: Any) -> None:
        """Deliver a sample according to the policy, then trigger an event input."""
        q = self.queue
        if q is None:
            self.value = sample
            self.new = True
        elif q.maxlen is not None or len(q) < max(int(self.policy.size), 1):
            q.append(sample)
        else:
            return  # BUFFER full: the newest sample is dropped, no event
        inp = self.input
        if inp.event:
            inp.owner._triggered = True  # TaskContext._trigger, without the call

    def pop(self) -> tuple[bool, Any]:
        """Take the next new sample, if any."""
        q = self.queue
        if q is None:
            if self.new:
                self.new = False
                return True, self.value
            return False, None
        if q:
            return True, q.popleft()
        return False, None

    def disconnect(self) -> None:
        """Remove this channel from both ports."""
        if self in self.output.channels:
            self.output.channels.remove(self)
        if self in self.input.channels:
            self.input.channels.remove(self)
        _rewired(self)


class Port:
    """Common part of input and output ports."""
    direction = ""

    def __init__(self, name: str, type_name: str, owner: "TaskContext", size: int | str | None = None,
                 doc: str = "", path: str = "") -> None:
        self.name = name
        self.type = lookup_type(type_name).name
        self.owner = owner
        self._size = size
        self.doc = doc
        self.path = path or name  # the port's name inside its component, with services
        self.channels: list[Channel] = []

    @property
    def full_name(self) -> str:
        """``Component.service.port``."""
        return f"{self.owner.name}.{self.path}"

    @property
    def size(self) -> int | None:
        """The vector size this port carries, if known (resolved from a property by name)."""
        s = self._size
        if isinstance(s, str):
            v = getattr(self.owner, s, None)
            return int(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None
        return s

    def connected(self) -> bool:
        """True when at least one connection exists."""
        return bool(self.channels)

    def disconnect(self) -> None:
        """Remove every connection of this port."""
        for ch in list(self.channels):
            ch.disconnect()


class OutputPort(Port):
    """A port a component writes; every connected channel receives the sample."""
    direction = "out"

    def __init__(self, *args: Any, **kw: Any) -> None:
        super().__init__(*args, **kw)
        self.last: Any = None
        self.sinks: list[Any] = []  # topic publishers and recorders: objects with push(sample)

    def write(self, sample: Any) -> None:
        """Send a sample to every connection (a DATA connection keeps only the latest)."""
        self.last = sample
        for ch in self.channels:
            if ch.queue is None:  # Channel.push for DATA, inlined: this is the hot path
                ch.value = sample
                ch.new = True
                inp = ch.input
                if inp.event:
                    inp.owner._triggered = True
            else:
                ch.push(sample)
        if self.sinks:
            for s in self.sinks:
                s.push(sample)


class InputPort(Port):
    """A port a component reads; an event port triggers its owner on new data."""
    direction = "in"

    def __init__(self, *args: Any, event: bool = False, **kw: Any) -> None:
        super().__init__(*args, **kw)
        self.event = event
        self.last: Any = None

    def read(self) -> tuple[FlowStatus, Any]:
        """Return (NewData, sample) for new data, else (OldData, last sample) or (NoData, None)."""
        for ch in self.channels:
            if ch.queue is None:  # Channel.pop for DATA, inlined: this is the hot path
                if ch.new:
                    ch.new = False
                    sample = self.last = ch.value
                    return NewData, sample
            elif ch.queue:
                sample = self.last = ch.queue.popleft()
                return NewData, sample
        last = self.last
        if last is None:
            return NoData, None
        return OldData, last

    def clear(self) -> None:
        """Forget the last sample and every queued one (RTT's ``clear``)."""
        self.last = None
        for ch in self.channels:
            while ch.pop()[0]:
                pass


def connect(a: Port, b: Port, policy: ConnPolicy | None = None) -> Channel:
    """Connect an output and an input port (either order); check the type (sizes: a warning)."""
    policy = policy or ConnPolicy()
    if isinstance(a, InputPort) and isinstance(b, OutputPort):
        a, b = b, a
    if not (isinstance(a, OutputPort) and isinstance(b, InputPort)):
        raise ConnectionError_(
            f"cannot connect {a.full_name} ({a.direction}put) to {b.full_name} ({b.direction}put): "
            "one must be an output port and the other an input port")
    check_compatible(a, b)
    for ch in a.channels:
        if ch.input is b:
            raise ConnectionError_(f"{a.full_name} is already connected to {b.full_name}")
    ch = Channel(a, b, policy)
    a.channels.append(ch)
    b.channels.append(ch)
    _rewired(ch)
    if policy.init and a.last is not None:
        ch.push(a.last)
    return ch


def _rewired(ch: Channel) -> None:
    # the fused schedule compiles hooks against the connections (core/specialise.py)
    for port in (ch.output, ch.input):
        engine = getattr(port.owner, "engine", None)
        if engine is not None:
            engine.invalidate()


def check_compatible(out: OutputPort, inp: InputPort) -> None:
    """Raise ConnectionError_ unless the two ports carry the same type.

    Vector sizes are data, as in RTT: ports of different declared sizes are connected
    with a warning, and the reader applies the library's size rule (core/samples.py).
    """
    if out.type != inp.type:
        raise ConnectionError_(
            f"cannot connect {out.full_name} ({out.type}) to {inp.full_name} ({inp.type}): types differ")
    if lookup_type(out.type).sized:
        so, si = out.size, inp.size
        if so is not None and si is not None and so != si:
            rule = RULE_SHORT if so < si else RULE_LONG
            log.warning("connecting %s (%d elements) to %s (%d elements): the sizes differ; RTT "
                        "checks only the type, so they are connected, and at %s %s",
                        out.full_name, so, inp.full_name, si, inp.full_name, rule)


@dataclass
class Decl:
    """Class-level declaration of a port: ``out = Output("doubles", size="vector_size")``."""
    type: str
    name: str = ""
    event: bool = False
    size: int | str | None = None
    doc: str = ""
    attr: str = field(default="", repr=False)

    def __set_name__(self, owner: type, attr: str) -> None:
        self.attr = attr
        if not self.name:
            self.name = attr.rstrip("_")


class Input(Decl):
    """Declare an input port on a component class (``event=True`` for an event port)."""


class Output(Decl):
    """Declare an output port on a component class."""


def _coerce_policy(value: Any, what: str) -> ConnPolicy:
    if not isinstance(value, ConnPolicy):
        from .types import describe
        raise PropertyTypeError(f"{what} expects ConnPolicy, got {describe(value)}")
    return replace(value)


# a script value type (``var ConnPolicy cp``), never a property's or a port's
register_type("ConnPolicy", ConnPolicy, coerce=_coerce_policy, script=("ConnPolicy",), property_type=False)
