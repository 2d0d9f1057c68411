"""TaskContext: the component base class, with RTT's lifecycle and declared interface."""
from __future__ import annotations

import builtins
import logging
import math
import traceback
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, ClassVar


from .errors import DeployerError, LifecycleError
from .lifecycle import ALLOWED, State
from .operations import operation
from .ports import Decl, Input, Output
from .properties import Property, PropertySlot, same_value
from .service import Service

if TYPE_CHECKING:
    from .activity import Activity
    from .engine import Engine

log = logging.getLogger("deployer")

#: ``_wake_tick`` of a component that asked for no wake-up.
NEVER = 1 << 62

#: ``TaskContext.report_once``: when a reported problem is forgotten -> the message's ending.
_REPORT_ENDINGS = {"start": "(reported once until the next start)",
                   "configure": "(reported once until the next configure)",
                   "never": "(reported once)"}


class TaskContext(Service):
    """A component: ports, properties, operations and services, driven through RTT's lifecycle.

    Subclasses declare their interface as class attributes (``Property``, ``Input``,
    ``Output``, methods marked ``@operation``) and override the hooks. Hooks return
    False to refuse a transition; an exception in ``update_hook`` puts the component
    in the Exception state.
    """

    #: Registered type name, set by the ``@component`` decorator.
    type_name: ClassVar[str] = "TaskContext"
    #: False when no output depends on an input within the same tick (a plant, a bus, a
    #: unit delay): connections into such a component do not order the schedule, so it
    #: may close a feedback loop.
    feedthrough: ClassVar[bool] = True
    #: Whether the update may read or change other components (their properties, states
    #: or operations), not only its own ports and attributes and its slaves'. None: when
    #: it has peers, the way an RTT component reaches others. Between compiled components
    #: the engine writes their state back before such an update and reads it again after
    #: (deployer/core/segments.py), so that it sees them as in the interpreted mode.
    #: "lifecycle": it reaches them only by their states and lifecycle operations (a
    #: supervisor), which write the kernels' state back when called, and only then.
    reaches_peers: ClassVar[bool | str | None] = None
    #: While the component's state lives in a compiled segment's arrays (segments.py):
    #: writes every segment back, before a lifecycle transition reads or changes it.
    _surface: Callable[[], None] | None = None

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        for attr, decl in vars(cls).items():
            if isinstance(decl, (Property, Decl)) and callable(getattr(TaskContext, attr, None)):
                raise TypeError(
                    f"{cls.__name__}.{attr}: a declaration may not take the name of TaskContext.{attr}; "
                    f"call the attribute {attr}_ and pass name=\"{attr}\"")

    def __init__(self, name: str) -> None:
        super().__init__(name, self)
        self.state = State.Init
        self.peers: dict[str, TaskContext] = {}
        self.engine: Engine | None = None
        self.activity: Activity | None = None
        self._triggered = False
        self._wake_tick = NEVER  # wake_after: the tick at which the engine runs it anyway
        self.exception_message = ""
        self.last_error = ""
        self.property_aliases: dict[str, str] = {}
        self.pinned: dict[str, Any] = {}
        #: Structural properties written since the last configure (start refuses then).
        self.configured_with_stale: set[str] = set()
        #: Ports and properties the last configure made: (kind, service path, name).
        self.made_at_configure: set[tuple[str, str, str]] = set()
        #: While configure runs: what it has (re)declared so far; None otherwise.
        self.declaring: set[tuple[str, str, str]] | None = None
        self._reported: dict[str, str] = {}  # report_once: problem key -> when it is forgotten
        self._declare()
        self.add_lifecycle_operations()
        self.state = State.PreOperational

    # -- declaration -------------------------------------------------------------------
    def _declare(self) -> None:
        seen: set[str] = set()
        for klass in type(self).__mro__:
            for attr, decl in vars(klass).items():
                if attr in seen:
                    continue
                seen.add(attr)
                if isinstance(decl, Property):
                    setattr(self, attr, decl.initial())
                    self.properties[decl.name] = PropertySlot(self, decl, decl.name)
                    for alias in decl.aliases:
                        self.property_aliases[alias] = decl.name
                elif isinstance(decl, Input):
                    setattr(self, attr, self.add_input(decl.name, decl.type, decl.event, decl.size, decl.doc))
                elif isinstance(decl, Output):
                    setattr(self, attr, self.add_output(decl.name, decl.type, decl.size, decl.doc))
                elif callable(decl) and hasattr(decl, "__operation__"):
                    op_name, doc = decl.__operation__
                    self.add_operation(op_name, getattr(self, attr), doc)

    @classmethod
    def declarations(cls) -> dict[str, list[Any]]:
        """The class's declared properties, ports and operations (for docs and ``ls``)."""
        out: dict[str, list[Any]] = {"properties": [], "ports": [], "operations": []}
        seen: set[str] = set()
        for klass in cls.__mro__:
            for attr, decl in vars(klass).items():
                if attr in seen:
                    continue
                seen.add(attr)
                if isinstance(decl, Property):
                    out["properties"].append(decl)
                elif isinstance(decl, Decl):
                    out["ports"].append(decl)
                elif callable(decl) and hasattr(decl, "__operation__") and klass is not TaskContext:
                    out["operations"].append(decl.__operation__)
        return out

    def property(self, name: str) -> PropertySlot:
        """The property ``name`` (or a declared alias of it)."""
        return super().property(self.property_aliases.get(name, name))

    def pin(self, name: str, value: Any) -> None:
        """Set property ``name`` and keep it against later writes (``--set``); a property
        that only configure makes gets it when configure does."""
        name = self.property_aliases.get(name, name)
        if name in self.properties:
            self.properties[name].pin(value)
        else:
            self.pinned[name] = value

    # -- time --------------------------------------------------------------------------
    def time(self) -> float:
        """The engine's clock in seconds (simulated or wall clock): never the OS clock."""
        return self.engine.clock.now() if self.engine is not None else 0.0

    def period(self) -> float:
        """This component's activity period in seconds (0 for event-driven)."""
        return self.activity.period if self.activity is not None else 0.0

    # -- hooks (override) --------------------------------------------------------------
    def configure_hook(self) -> bool:
        """Validate properties and create dynamic ports; return False to stay PreOperational."""
        return True

    def start_hook(self) -> bool:
        """Prepare to run; return False to stay Stopped."""
        return True

    def update_hook(self) -> None:
        """One step of the component's work."""

    def error_hook(self) -> None:
        """Runs instead of ``update_hook`` while in RunTimeError."""

    def stop_hook(self) -> None:
        """Runs when leaving Running."""

    def cleanup_hook(self) -> None:
        """Runs when going back to PreOperational."""

    def exception_hook(self) -> None:
        """Runs on entering the Exception state."""

    # -- lifecycle ---------------------------------------------------------------------
    def _surfaced(self) -> None:
        """Its state written back first, when it lives in a compiled segment's arrays."""
        if self._surface is not None:
            self._surface()

    def _check(self, transition: str) -> bool:
        self._surfaced()
        if self.state in ALLOWED[transition]:
            return True
        self.last_error = f"cannot {transition} from state {self.state.name}"
        log.warning("%s: %s", self.name, self.last_error)
        return False

    def wake_after(self, seconds: float) -> None:
        """Run this component's update at the first tick ``seconds`` from now, unless an
        event runs it earlier (each run cancels the wake-up; ask again). A watchdog: an
        event-driven safety uses it to notice that its inputs stopped arriving."""
        engine = self.engine
        if engine is not None:
            self._wake_tick = engine.clock.tick + max(1, math.ceil(seconds / engine.clock.dt - 1e-9))

    def _guarded(self, hook: Any, transition: str) -> bool:
        self.last_error = ""
        try:
            ok = hook() is not False
            if not ok:
                self.last_error = f"{transition}_hook returned false"
        except DeployerError as exc:  # a refusal with a reason (bad property, missing port)
            ok = False
            self.last_error = str(exc)
        except Exception as exc:  # a hook's failure is the component's, not the deployer's
            self._enter_exception(f"{transition} failed: {type(exc).__name__}: {exc}", exc)
            self.last_error = self.exception_message
            return False
        if not ok:
            log.error("%s: %s refused: %s", self.name, transition, self.last_error)
        return ok

    @builtins.property  # the name ``property`` is TaskContext.property in this class body
    def is_running(self) -> bool:
        """True in Running and RunTimeError: property writes are then checked (Property)."""
        return self.state is State.Running or self.state is State.RunTimeError

    @builtins.property
    def is_configured(self) -> bool:
        """True in Stopped (configured, not running)."""
        return self.state is State.Stopped

    def check_properties(self, structural_only: bool = False) -> None:
        """Raise LifecycleError naming the first property whose value breaks its declaration
        (``Property.size``, ``finite``, ``min`` ...); the core calls it before configure
        (structural properties) and before start (all)."""
        for slot in list(self.properties.values()):
            if structural_only and not slot.decl.structural:
                continue
            problem = slot.check()
            if problem:
                raise LifecycleError(f"{self.name}: {problem}")

    def _configure_checked(self) -> bool | None:
        self.check_properties(structural_only=True)
        self.declaring = set()
        try:
            ok = self.configure_hook()
        except BaseException:
            self.made_at_configure |= self.declaring   # nothing is removed by a failed configure
            raise
        finally:
            declared, self.declaring = self.declaring, None
        if ok is False:
            self.made_at_configure |= declared
            return ok
        self._remove_made(self.made_at_configure - declared)
        self.made_at_configure = declared
        self.configured_with_stale.clear()
        for name, value in self.pinned.items():    # --set of a property configure made
            if name in self.properties and not same_value(self.properties[name].get(), value):
                self.properties[name].set(value)
        return ok

    def _remove_made(self, keys: set[tuple[str, str, str]]) -> None:
        """Remove ports and properties a configure made (they were not declared again, or
        the component is cleaned up)."""
        for kind, path, name in keys:
            svc: Service | None = self
            for part in [p for p in path.split(".") if p]:
                svc = svc.services.get(part) if svc is not None else None
            if svc is None:
                continue          # the component removed that service itself
            if kind == "port":
                svc.remove_port(name)
            else:
                svc.remove_property(name)

    def _start_checked(self) -> bool | None:
        if self.configured_with_stale:
            names = ", ".join(sorted(self.configured_with_stale))
            raise LifecycleError(f"{self.name}: {names} changed since configure, which shapes the "
                                 "component from them: configure again before start")
        self.check_properties()
        return self.start_hook()

    def configure(self) -> bool:
        """PreOperational/Stopped -> Stopped when ``configure_hook`` accepts."""
        if not self._check("configure"):
            return False
        self._forget_reports("configure")
        if self._guarded(self._configure_checked, "configure"):
            self.state = State.Stopped
            return True
        if self.state != State.Exception:
            self.state = State.PreOperational
        return False

    def start(self) -> bool:
        """Stopped -> Running when ``start_hook`` accepts."""
        if not self._check("start"):
            return False
        self._forget_reports("start")
        self._wake_tick = NEVER            # before the hook: it may ask for a wake-up
        if self._guarded(self._start_checked, "start"):
            self.state = State.Running
            self._triggered = False
            if self.engine is not None:
                self.engine.on_started(self)
            return True
        return False

    def stop(self) -> bool:
        """Running/RunTimeError -> Stopped (``stop_hook`` runs)."""
        if not self._check("stop"):
            return False
        if self._guarded(self.stop_hook, "stop"):
            self.state = State.Stopped
            return True
        return False

    def cleanup(self) -> bool:
        """Stopped -> PreOperational (``cleanup_hook`` runs, then the ports and properties
        configure made are removed)."""
        if not self._check("cleanup"):
            return False
        if self._guarded(self.cleanup_hook, "cleanup"):
            self._remove_made(self.made_at_configure)
            self.made_at_configure = set()
            self.state = State.PreOperational
            return True
        return False

    def error(self) -> None:
        """Running -> RunTimeError: ``error_hook`` runs instead of ``update_hook``."""
        self._surfaced()
        if self.state in ALLOWED["error"]:
            self.state = State.RunTimeError

    def recover(self) -> bool:
        """RunTimeError -> Running, Exception -> Stopped."""
        self._surfaced()
        if self.state == State.RunTimeError:
            self.state = State.Running
            return True
        if self.state == State.Exception:
            self.state = State.Stopped
            return True
        return False

    def exception(self) -> None:
        """Enter Exception: stop and cleanup hooks run, then ``exception_hook``."""
        self._enter_exception("exception() called", None)

    def fatal(self) -> None:
        """Enter FatalError, from which nothing recovers."""
        self.state = State.FatalError

    def _enter_exception(self, message: str, exc: BaseException | None) -> None:
        previous = self.state
        self.state = State.Exception
        self.exception_message = message
        if exc is not None:
            log.debug("%s", "".join(traceback.format_exception(exc)))
        for hook, needed in ((self.stop_hook, State.Running), (self.cleanup_hook, State.Stopped)):
            if previous >= needed:
                try:
                    hook()
                except Exception as e:  # already failing: report, keep going
                    log.error("%s: %s raised during exception handling: %s", self.name, hook.__name__, e)
        try:
            self.exception_hook()
        except Exception as e:
            log.error("%s: exception_hook raised: %s", self.name, e)
        if self.engine is not None:
            self.engine.report_exception(self, message)

    def step(self) -> None:
        """Run one execution cycle as the activity would (update or error hook)."""
        state = self.state
        try:
            if state is State.Running:
                self.update_hook()
            elif state is State.RunTimeError:
                self.error_hook()
        except Exception as exc:
            self._update_failed(exc)

    def _update_failed(self, exc: Exception) -> None:
        self._enter_exception(f"update failed: {type(exc).__name__}: {exc}", exc)

    def _trigger(self) -> None:
        self._triggered = True

    # -- the lifecycle as script operations --------------------------------------------
    def add_lifecycle_operations(self) -> None:
        """Expose the RTT TaskCore operations (configure, start, isRunning, ...)."""
        ops = {
            "configure": self.configure, "start": self.start, "stop": self.stop,
            "cleanup": self.cleanup, "recover": self.recover, "error": self.error,
            "activate": lambda: self.state >= State.Stopped,
            "isRunning": lambda: self.is_running,
            "isConfigured": lambda: self.state >= State.Stopped,
            "isActive": lambda: self.state >= State.PreOperational,
            "inException": lambda: self.state == State.Exception,
            "inFatalError": lambda: self.state == State.FatalError,
            "inRunTimeError": lambda: self.state == State.RunTimeError,
            "getState": lambda: self.state.name,
            "getPeriod": self.period,
            "getName": lambda: self.name,
            "trigger": self._trigger_op, "update": self._update_op,
        }
        for name, fn in ops.items():
            self.add_operation(name, fn)

    def _trigger_op(self) -> bool:
        self._trigger()
        return True

    def _update_op(self) -> bool:
        self.step()
        return self.is_running

    def report_once(self, key: str, message: str, level: int = logging.WARNING,
                    until: str = "start") -> bool:
        """Log ``message`` (prefixed with the component's name, so the caller does not name
        it) the first time the problem ``key`` occurs; True if it was logged.

        ``until`` is when the component forgets the problem and reports it again:
        ``"start"`` (every start, so a restarted component reports again), ``"configure"``
        (every configure: for a component whose state survives a stop and start) or
        ``"never"``. The message ends saying which: "(reported once until the next
        start)", "(reported once until the next configure)", "(reported once)".

        A component fed bad data at 1 kHz must not flood the log: one message per problem
        is what an operator can act on.
        """
        ending = _REPORT_ENDINGS[until]
        if key in self._reported:
            return False
        self._reported[key] = until
        log.log(level, "%s: %s %s", self.name, message, ending)
        return True

    def _forget_reports(self, when: str) -> None:
        if self._reported:
            self._reported = {k: u for k, u in self._reported.items() if u != when}

    def require(self, condition: bool, message: str) -> None:
        """Raise LifecycleError(message) unless ``condition``: for configure/start checks."""
        if not condition:
            raise LifecycleError(message)

    def __repr__(self) -> str:
        return f"<{self.type_name} {self.name} {self.state.name}>"


__all__ = ["TaskContext", "Property", "Input", "Output", "operation", "State"]
