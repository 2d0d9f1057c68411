"""The component type registry: ``@component("FILTERS::LeadLag")`` on a TaskContext subclass."""
from __future__ import annotations

import importlib
import logging
from collections.abc import Callable
from importlib.metadata import entry_points

from .errors import not_found

log = logging.getLogger("deployer")

_TYPES: dict[str, type] = {}


def component(type_name: str) -> Callable[[type], type]:
    """Register a TaskContext subclass under its Orocos type name. A name registered
    before by another class is replaced, with a warning naming both (a user's own
    ``MATH::Gain`` would otherwise replace the library's in silence)."""
    def register(cls: type) -> type:
        cls.type_name = type_name
        old = _TYPES.get(type_name)
        if old is not None and _where(old) != _where(cls):
            log.warning("component type %s was %s; %s registers it again and replaces it (give "
                        "your own component a name of its own, e.g. MYPKG::Gain)",
                        type_name, _where(old), _where(cls))
        _TYPES[type_name] = cls
        return cls
    return register


def _where(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def component_type(type_name: str) -> type:
    """The class registered as ``type_name``; raise with close matches if unknown."""
    ensure_library()
    try:
        return _TYPES[type_name]
    except KeyError:
        raise not_found("component type", type_name, "the component registry", _TYPES) from None


def component_types() -> dict[str, type]:
    """Every registered type name and its class."""
    ensure_library()
    return dict(_TYPES)


_library_loaded = False


def ensure_library() -> None:
    """Import every installed component library once.

    Libraries announce themselves as entry points in the group ``deployer.components``
    (the project's own: ``blocks.library`` and ``sergio.components``), so the runtime
    knows none of them by name.
    """
    global _library_loaded
    if _library_loaded:
        return
    _library_loaded = True
    for ep in entry_points(group="deployer.components"):
        importlib.import_module(ep.value)
