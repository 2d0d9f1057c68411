"""Services: named groups of ports, properties and operations (a component is the root one)."""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .errors import not_found
from .operations import Operation
from .ports import InputPort, OutputPort, Port
from .properties import Property, PropertySlot
from .types import lookup_type

if TYPE_CHECKING:
    from .component import TaskContext


class Service:
    """A named interface inside a component, e.g. ``Soem.Slave_1001``."""

    def __init__(self, name: str, component: "TaskContext", path: str = "") -> None:
        self.name = name
        self.component = component
        self.path = path  # "" for the root service, "Slave_1001" or "a.b" for nested ones
        self.ports: dict[str, Port] = {}
        self.properties: dict[str, PropertySlot] = {}
        self.operations: dict[str, Operation] = {}
        self.services: dict[str, Service] = {}

    @property
    def full_name(self) -> str:
        """``Component`` or ``Component.service``."""
        return f"{self.component.name}.{self.path}" if self.path else self.component.name

    def _port_path(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def add_input(self, name: str, type_name: str, event: bool = False,
                  size: int | str | None = None, doc: str = "") -> InputPort:
        """Create an input port in this service.

        Made in ``configure_hook``, a port is the component's until its next configure:
        declared again the same way (type, event, size), it is the same port, and its
        connections survive; not declared again, it is removed; cleanup removes it.
        """
        return self._add_port(InputPort, name, type_name, size, doc, event=event)  # type: ignore[return-value]

    def add_output(self, name: str, type_name: str, size: int | str | None = None,
                   doc: str = "") -> OutputPort:
        """Create an output port in this service (``add_input`` says what configure does)."""
        return self._add_port(OutputPort, name, type_name, size, doc)  # type: ignore[return-value]

    def _add_port(self, cls: type, name: str, type_name: str, size: int | str | None, doc: str,
                  **kw: Any) -> Port:
        comp, key = self.component, ("port", self.path, name)
        old = self.ports.get(name)
        if comp.declaring is not None and old is not None and key in comp.made_at_configure \
                and type(old) is cls and old.type == lookup_type(type_name).name and old._size == size \
                and getattr(old, "event", False) == kw.get("event", False):
            old.doc = doc
            comp.declaring.add(key)
            return old
        if old is not None:
            old.disconnect()
        port = cls(name, type_name, comp, size=size, doc=doc, path=self._port_path(name), **kw)
        self.ports[name] = port
        if comp.declaring is not None:
            comp.declaring.add(key)
        return port

    def add_property(self, name: str, type_name: str, default: Any = None, doc: str = "",
                     unit: str = "", attr: str = "", **rules: Any) -> PropertySlot:
        """Create a property at run time; its value lives in ``component.<attr or name>``.
        ``rules`` are Property's validity rules (``size``, ``finite``, ``min`` ...). Made in
        ``configure_hook``, it keeps its value when the next configure declares it again
        with the same type, and is removed when it does not (as ports are)."""
        comp, key = self.component, ("property", self.path, name)
        decl = Property(type_name, default, doc, unit, name=name, **rules)
        decl.attr = attr or name
        old = self.properties.get(name)
        keep = (comp.declaring is not None and old is not None and key in comp.made_at_configure
                and old.decl.type == type_name and old.decl.attr == decl.attr)
        if not keep:
            setattr(comp, decl.attr, decl.initial())
        slot = PropertySlot(comp, decl, name)
        self.properties[name] = slot
        if comp.declaring is not None:
            comp.declaring.add(key)
        return slot

    def remove_property(self, name: str) -> None:
        """Remove a property and the attribute holding its value."""
        slot = self.properties.pop(name, None)
        if slot is not None:
            try:  # not ``vars(component)``: that turns its inline attributes into a dict
                delattr(self.component, slot.decl.attr)
            except AttributeError:
                pass

    def add_operation(self, name: str, fn: Any, doc: str = "") -> Operation:
        """Expose a callable as an operation of this service."""
        op = Operation(name, fn, self.full_name, doc)
        self.operations[name] = op
        return op

    def provides(self, name: str) -> "Service":
        """Return the sub-service ``name``, creating it if needed."""
        if name not in self.services:
            path = f"{self.path}.{name}" if self.path else name
            self.services[name] = Service(name, self.component, path)
        return self.services[name]

    def remove_port(self, name: str) -> None:
        """Disconnect and remove a port (used by ``cleanup_hook`` of dynamic components)."""
        port = self.ports.pop(name, None)
        if port is not None:
            port.disconnect()

    def port(self, name: str) -> Port:
        """The port ``name``; raise with suggestions if missing."""
        try:
            return self.ports[name]
        except KeyError:
            raise not_found("port", name, self.full_name, self.ports) from None

    def property(self, name: str) -> PropertySlot:
        """The property ``name``; raise with suggestions if missing."""
        try:
            return self.properties[name]
        except KeyError:
            raise not_found("property", name, self.full_name, self.properties) from None

    def operation(self, name: str) -> Operation:
        """The operation ``name``; raise with suggestions if missing."""
        try:
            return self.operations[name]
        except KeyError:
            raise not_found("operation", name, self.full_name, self.operations) from None

    def member_names(self) -> list[str]:
        """Every name reachable in this service, for suggestions."""
        return [*self.ports, *self.properties, *self.operations, *self.services]

    def all_ports(self) -> list[Port]:
        """Ports of this service and every nested one."""
        out = list(self.ports.values())
        for s in self.services.values():
            out.extend(s.all_ports())
        return out
