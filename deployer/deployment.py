"""The Deployer: itself a component, whose operations are the script verbs."""
from __future__ import annotations

import importlib
import logging
import math
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .core.activity import Activity
from .core.component import TaskContext
from .core.engine import Engine
from .core.errors import DeployerError, not_found
from .core.ports import ConnPolicy, Port, connect
from .core.registry import component_type, component_types
from .services import ROS_TRANSPORT, SERVICES

log = logging.getLogger("deployer")

#: The shortest period an activity may have (1 us): the engine ticks at the gcd of all periods.
MIN_PERIOD = 1e-6


def check_name(name: Any) -> None:
    """Refuse a component name a script could not use: empty, not printable (control
    characters, a newline), or with a dot or a quote (``Comp.port`` would not find it)."""
    if not isinstance(name, str) or not name:
        raise DeployerError(f"a component name must be a non-empty string, got {name!r}")
    bad = next((c for c in name if not c.isprintable() or c in ".\"'" or c.isspace()), None)
    if bad is not None:
        raise DeployerError(f"component name {name!r}: {_char(bad)} is not allowed (names are printable, "
                            "without spaces, dots or quotes, so that scripts can address them)")


def _char(c: str) -> str:
    if c.isspace() and c != " ":
        return f"the control character {c!r}"
    return {" ": "a space", ".": "a dot", '"': "a quote", "'": "a quote"}.get(c, f"the character {c!r}")


class Deployer(TaskContext):
    """Loads components, gives them activities, connects their ports (RTT's
    DeploymentComponent). Every loaded component is its peer."""

    type_name = "OCL::DeploymentComponent"

    def __init__(self, name: str = "Deployer", engine: Engine | None = None,
                 out: Callable[[str], None] | None = None) -> None:
        check_name(name)
        super().__init__(name)
        self.engine_ = engine or Engine()
        self.environment: dict[str, str] = dict(os.environ)
        self.script_dirs: list[Path] = []
        self.overrides: dict[str, dict[str, Any]] = {}
        self.on_wait: Callable[[], None] | None = None
        self._out = out or print
        self.imported: list[str] = []
        for name_, fn in [
            ("loadComponent", self.load_component), ("unloadComponent", self.unload_component),
            ("setActivity", self.set_activity), ("setPeriodicActivity", self.set_activity),
            ("setSlaveActivity", self.set_slave_activity),
            ("setMasterSlaveActivity", self.set_master_slave_activity),
            ("connect", self.connect_ports), ("connectPorts", self.connect_ports),
            ("stream", self.stream), ("addPeer", self.add_peer), ("connectPeers", self.add_peer),
            ("loadService", self.load_service), ("import", self.import_package),
            ("require", self.require_service), ("path", self.add_path),
            ("waitForInterrupt", self.wait_for_interrupt),
            ("displayComponentTypes", self.display_component_types),
            ("configureComponents", self.configure_all), ("startComponents", self.start_all),
            ("kickStart", self.kick_start), ("stopComponents", self.stop_all),
            ("cleanupComponents", self.cleanup_all),
        ]:
            self.add_operation(name_, fn, (fn.__doc__ or "").strip().split("\n")[0])
        self.services["ros"] = SERVICES["ros"](self, self)

    # -- helpers -----------------------------------------------------------------------
    @property
    def engine_components(self) -> dict[str, TaskContext]:
        """Loaded components by name."""
        return self.engine_.components

    def out(self, line: str) -> None:
        """Print a line of script output."""
        self._out(line)

    def resolve_path(self, p: str) -> Path:
        """A path as given, else relative to the running script's directory."""
        path = Path(p)
        if path.is_absolute() or path.exists() or not self.script_dirs:
            return path
        return self.script_dirs[-1] / path

    def get_component(self, name: str) -> TaskContext:
        """A loaded component (or this deployer) by name; raise with suggestions."""
        if name == self.name:
            return self
        try:
            return self.engine_.components[name]
        except KeyError:
            raise not_found("component", name, f"deployer {self.name}", self.engine_.components) from None

    def find_port(self, name: str) -> Port:
        """Resolve ``Comp.port`` or ``Comp.service.port``."""
        parts = name.split(".")
        if len(parts) < 2:
            raise DeployerError(f"'{name}' is not a port name: expected 'Component.port'")
        svc: Any = self.get_component(parts[0])
        for part in parts[1:-1]:
            if part not in svc.services:
                raise not_found("service", part, svc.full_name, svc.services)
            svc = svc.services[part]
        return svc.port(parts[-1])

    # -- the script verbs --------------------------------------------------------------
    def load_component(self, name: str, type_name: str) -> bool:
        """Create a component of a registered type."""
        check_name(name)
        if name in self.engine_.components or name == self.name:
            raise DeployerError(f"a component named '{name}' already exists")
        comp = component_type(type_name)(name)
        self.engine_.add(comp)
        self.peers[name] = comp
        for prop, value in self.overrides.get(name, {}).items():
            comp.pin(prop, value)   # a property made at configure: the core applies it then
        return True

    def unload_component(self, name: str) -> bool:
        """Remove a stopped component."""
        comp = self.get_component(name)
        if comp.is_running:
            raise DeployerError(f"cannot unload {name}: it is running")
        self.engine_.remove(name)
        self.peers.pop(name, None)
        return True

    def set_activity(self, name: str, period: float, priority: int = 0, scheduler: int = 0) -> bool:
        """Give a component a periodic (period > 0) or event-driven (period 0) activity."""
        if not isinstance(period, (int, float)) or isinstance(period, bool) or not math.isfinite(period) \
                or period < 0 or 0 < period < MIN_PERIOD:
            raise DeployerError(f"setActivity({name}): the period must be 0 (event-driven) or a finite "
                                f"number of seconds of at least {MIN_PERIOD:g}, got {period!r}")
        self.engine_.set_activity(self.get_component(name), Activity(float(period), int(priority), int(scheduler)))
        return True

    def set_slave_activity(self, name: str, period: float = 0.0) -> bool:
        """Make a component run only when updated explicitly."""
        self.engine_.set_activity(self.get_component(name), Activity(float(period), slave=True))
        return True

    def set_master_slave_activity(self, master: str, slave: str) -> bool:
        """Make ``slave`` run right after ``master`` each time the master runs."""
        self.get_component(master)
        self.engine_.set_activity(self.get_component(slave), Activity(slave=True, master=master))
        return True

    def connect_ports(self, a: str, b: str, policy: ConnPolicy | None = None) -> bool:
        """Connect two ports (either order) with a connection policy."""
        ch = connect(self.find_port(a), self.find_port(b), policy or ConnPolicy())
        self.engine_.invalidate()
        try:
            self.engine_.check_loops()
        except DeployerError:
            ch.disconnect()
            raise
        return True

    def stream(self, port: str, policy: ConnPolicy) -> bool:
        """Bind a port to a topic of the in-process bus (``ros.topic("/name")``)."""
        if not isinstance(policy, ConnPolicy) or policy.transport != ROS_TRANSPORT or not policy.name_id:
            raise DeployerError(f"stream({port}, ...): expected ros.topic(\"/name\") as the policy")
        self.engine_.topics.stream(self.find_port(port), policy.name_id, policy)
        self.engine_.invalidate()
        self.engine_.check_loops()
        return True

    def add_peer(self, a: str, b: str) -> bool:
        """Make component ``b`` a peer of ``a``."""
        ca, cb = self.get_component(a), self.get_component(b)
        ca.peers[cb.name] = cb
        return True

    def load_service(self, comp: str, service: str) -> bool:
        """Load a service (os, print, marshalling, ros) into a component."""
        target = self.get_component(comp)
        if service not in SERVICES:
            raise not_found("service", service, "the service registry", SERVICES)
        if service not in target.services:
            target.services[service] = SERVICES[service](target, self)
        return True

    def require_service(self, service: str) -> bool:
        """Load a global service into the deployer (``require("print")``)."""
        return self.load_service(self.name, service)

    def import_package(self, name: str) -> bool:
        """Import a Python module path registering component types (searched on the Python
        path, then in the folders of the scripts run so far and the working folder); an
        Orocos package name (no dot, not a Python module) is accepted: the project's
        library is always loaded."""
        component_types()
        # a user's own module lies beside the script or in the working folder: both are
        # searched, after everything installed (so they never shadow a library)
        for folder in [*reversed(self.script_dirs), Path.cwd()]:
            if str(folder) not in sys.path:
                sys.path.append(str(folder))
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name.split(".")[0] and exc.name != name:
                raise DeployerError(f"import(\"{name}\"): {exc}") from None
            if "." in name or "/" in name:
                raise DeployerError(f"import(\"{name}\"): no Python module of that name") from None
            log.debug("import(%r): an Orocos package; its types come from the loaded libraries", name)
        self.imported.append(name)
        return True

    def add_path(self, p: str) -> bool:
        """Add a directory to the module search path (RTT's ``path``)."""
        sys.path.insert(0, str(self.resolve_path(p)))
        return True

    def wait_for_interrupt(self) -> bool:
        """Run the activities until the run ends (duration, a finish request, Ctrl-C)."""
        if self.on_wait is not None:
            self.on_wait()
        return True

    def display_component_types(self) -> bool:
        """Print every registered component type."""
        for name in sorted(component_types()):
            self.out(f"   {name}")
        return True

    def _all(self, method: str) -> bool:
        ok = True
        for comp in list(self.engine_.components.values()):
            ok = getattr(comp, method)() and ok
        return ok

    def configure_all(self) -> bool:
        """Configure every loaded component."""
        return self._all("configure")

    def start_all(self) -> bool:
        """Start every loaded component."""
        return self._all("start")

    def kick_start(self) -> bool:
        """Configure then start every loaded component."""
        return self.configure_all() and self.start_all()

    def stop_all(self) -> bool:
        """Stop every running component."""
        return self._all("stop")

    def cleanup_all(self) -> bool:
        """Clean up every stopped component."""
        return self._all("cleanup")
