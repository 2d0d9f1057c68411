"""What a real-time run asks of the operating system, as RTT's deployer asks it.

Orocos gives an ``ORO_SCHED_RT`` activity a SCHED_FIFO thread at its priority, and a
real-time deployment locks its memory so that no page fault stalls a cycle. The engine
runs every activity in one thread, so that thread takes the highest priority any
real-time activity asked for. Where the OS refuses (no CAP_SYS_NICE, no rtprio limit)
the run goes on under SCHED_OTHER with a warning, as RTT does.

Python adds one source of stalls RTT does not have: the cyclic garbage collector. Every
object that exists once the deployment is done lives until the end of the run, so it is
frozen out of the collector's reach (``gc.freeze``); collections then scan only the few
objects a tick creates and take microseconds, not milliseconds.
"""
from __future__ import annotations

import ctypes
import gc
import logging
import os
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

from .activity import Activity, SCHEDULERS

log = logging.getLogger("deployer")

_MCL_CURRENT, _MCL_FUTURE = 1, 2


@dataclass
class RealtimeSetup:
    """What was obtained for a real-time run (reported with the jitter figures)."""
    policy: str = "SCHED_OTHER"
    priority: int = 0
    memory_locked: bool = False
    gc_frozen: bool = False
    refused: list[str] = field(default_factory=list)

    def describe(self) -> str:
        got = f"{self.policy} priority {self.priority}" if self.policy != "SCHED_OTHER" else "SCHED_OTHER"
        extra = [w for w, ok in (("memory locked", self.memory_locked), ("gc frozen", self.gc_frozen)) if ok]
        return ", ".join([got, *extra]) + (f" (refused: {'; '.join(self.refused)})" if self.refused else "")


def requested_priority(activities: Iterable[Activity]) -> int | None:
    """The highest priority of the ORO_SCHED_RT activities, or None when there is none."""
    rt = [a.priority for a in activities if a.scheduler == SCHEDULERS["ORO_SCHED_RT"]]
    return max(rt) if rt else None


@contextmanager
def realtime_process(priority: int | None) -> Iterator[RealtimeSetup]:
    """Run the body with SCHED_FIFO at ``priority`` (None: stay SCHED_OTHER), memory
    locked and the garbage collector's existing objects frozen; restore all on exit."""
    setup = RealtimeSetup()
    old_policy = old_param = None
    if priority is not None and hasattr(os, "sched_setscheduler"):
        lo, hi = os.sched_get_priority_min(os.SCHED_FIFO), os.sched_get_priority_max(os.SCHED_FIFO)
        prio = min(max(int(priority), lo), hi)
        try:
            old_policy, old_param = os.sched_getscheduler(0), os.sched_getparam(0)
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(prio))
            setup.policy, setup.priority = "SCHED_FIFO", prio
        except OSError as exc:
            old_policy = None
            setup.refused.append(f"SCHED_FIFO priority {prio}: {exc.strerror}")
    locked = _mlockall()
    setup.memory_locked = locked is None
    if locked:
        setup.refused.append(f"mlockall: {locked}")
    gc.collect()
    gc.freeze()
    setup.gc_frozen = True
    for why in setup.refused:
        log.warning("real time: %s; running without it", why)
    try:
        yield setup
    finally:
        gc.unfreeze()
        if setup.memory_locked:
            _munlockall()
        if old_policy is not None:
            os.sched_setscheduler(0, old_policy, old_param)


def _mlockall() -> str | None:
    """Lock current and future pages; None on success, else why not."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.mlockall(_MCL_CURRENT | _MCL_FUTURE) == 0:
            return None
        return os.strerror(ctypes.get_errno())
    except (OSError, AttributeError) as exc:
        return str(exc)


def _munlockall() -> None:
    try:
        ctypes.CDLL(None).munlockall()
    except (OSError, AttributeError):
        pass
