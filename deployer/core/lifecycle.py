"""The RTT TaskCore state machine: states and which transition is allowed from where."""
from __future__ import annotations

from enum import IntEnum


class State(IntEnum):
    """RTT TaskCore states (values as in RTT, so ordering comparisons hold)."""
    Init = 0
    PreOperational = 1
    FatalError = 2
    Exception = 3
    Stopped = 4
    Running = 5
    RunTimeError = 6


#: transition -> states it may start from (RTT 2.x TaskCore).
ALLOWED: dict[str, tuple[State, ...]] = {
    "configure": (State.PreOperational, State.Stopped),
    "start": (State.Stopped,),
    "stop": (State.Running, State.RunTimeError),
    "cleanup": (State.Stopped,),
    "error": (State.Running, State.RunTimeError),
    "recover": (State.RunTimeError, State.Exception),
}
