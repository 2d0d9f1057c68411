"""Error types of the runtime, and the close-match suggestions every lookup error carries."""
from __future__ import annotations

import difflib
from collections.abc import Iterable


class DeployerError(Exception):
    """Base of every error the runtime reports to a user (printed without a traceback)."""


class LookupFailed(DeployerError, LookupError):
    """A named thing (component type, component, port, property, operation) does not exist."""


class ConnectionError_(DeployerError):
    """Two ports cannot be connected (type or size mismatch, wrong direction)."""


class PropertyTypeError(DeployerError, TypeError):
    """A value of the wrong type or size was written to a property."""


class LifecycleError(DeployerError):
    """A lifecycle transition is not allowed or was refused."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled as Ctrl-C is (the deployer command raises it from its handler):
    the run ends, the components are stopped and the records flushed."""


class ScheduleError(DeployerError):
    """The data-flow graph cannot be scheduled (an algebraic loop)."""


def suggest(name: str, candidates: Iterable[str]) -> str:
    """Return ' (did you mean: a, b?)' for the closest candidates, or ''."""
    matches = difflib.get_close_matches(name, list(candidates), n=3, cutoff=0.6)
    if not matches:
        lowered = {c.lower(): c for c in candidates}
        matches = [lowered[name.lower()]] if name.lower() in lowered else []
    return f" (did you mean: {', '.join(matches)}?)" if matches else ""


def not_found(kind: str, name: str, where: str, candidates: Iterable[str]) -> LookupFailed:
    """Build the standard 'no such X' error with suggestions."""
    candidates = sorted(candidates)
    return LookupFailed(f"{where} has no {kind} '{name}'{suggest(name, candidates)}")
